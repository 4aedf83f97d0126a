"""Reads a climatology aggregate with pyarrow (a real Parquet client) and records its schema,
metadata and values as JSON: the integration test compares the Rust reader's view of the same
file with this record (tests/data/climatology/pyarrow-readback.json). Not run in CI.

Usage (needs network once, for pip):
    python3 -m venv /tmp/clim-venv && /tmp/clim-venv/bin/pip install pyarrow pandas
    target/release/stratotether climatology scenarios/t1.toml \
        --wind scenarios/wind/siziwangqi-2019-07-synthetic.csv -o /tmp/agg.parquet
    /tmp/clim-venv/bin/python tools/check_climatology_parquet.py /tmp/agg.parquet \
        > tests/data/climatology/pyarrow-readback.json
"""

import json
import math
import sys

import pyarrow
import pyarrow.parquet as pq

table = pq.read_table(sys.argv[1])
meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
frame = table.to_pandas()
columns = []
for field in table.schema:
    values = table.column(field.name).to_pylist()
    values = [None if isinstance(v, float) and math.isnan(v) else v for v in values]
    columns.append({"name": field.name, "type": str(field.type), "nullable": field.nullable, "values": values})
record = {
    "reader": f"pyarrow {pyarrow.__version__}",
    "rows": table.num_rows,
    "pandas_dtypes": {c: str(t) for c, t in frame.dtypes.items()},
    "metadata_keys": sorted(meta),
    "columns": columns,
}
json.dump(record, sys.stdout, indent=1, default=str)
print()
