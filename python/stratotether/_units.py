"""CF-style units of the engine's unit-suffixed names (``max_tension_kgf`` → ``kgf``)."""

# Longest suffix first: ``_m_per_h`` before ``_h``, ``_m_s`` before ``_s``.
_SUFFIXES = [
    ("_m_per_h", "m h-1"),
    ("_kg_per_day", "kg day-1"),
    ("_m_s2", "m s-2"),
    ("_m_s", "m s-1"),
    ("_m2_s2", "m2 s-2"),
    ("_kgf", "kgf"),
    ("_deg", "degree"),
    ("_days", "day"),
    ("_kg", "kg"),
    ("_pa", "Pa"),
    ("_hpa", "hPa"),
    ("_m3", "m3"),
    ("_m", "m"),
    ("_n", "N"),
    ("_k", "K"),
    ("_s", "s"),
    ("_h", "h"),
]

_DIMENSIONLESS = {"ksf", "fill_fraction", "ratio_to_allowable", "safe_fraction", "dynamic_over_quasi_static"}


def units_of(name: str):
    """The CF units of ``name``, ``"1"`` for a dimensionless ratio, ``None`` when it has none."""
    base = name.rsplit("_", 1)[0] if name.endswith(("_min", "_max", "_median")) else name
    if base in _DIMENSIONLESS or base.endswith(("_fraction", "ksf")):
        return "1"
    for suffix, units in _SUFFIXES:
        if base.endswith(suffix):
            return units
    return None
