//! The observer of a run and the kind of run it observes.
//!
//! A kind of run ([`RunKind`]) names what its observers see: `Start` before the first record,
//! each `Record` in the run's order, and the `Summary` at the end. The driver calls
//! [`Observer::start`] once, [`Observer::records`] with each batch of records it has finished
//! (in order), and [`Observer::finish`] once at the end — after the last record, after an
//! interruption, and also when the run failed (`None`), so that a sink completes its file itself.
//! Every hook is fallible: a full disk or a closed pipe ends the run with the observer's error
//! after the records before it were delivered.

/// An observer's error, boxed: the driver only passes it on.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// A kind of run: the types its observers see.
pub trait RunKind {
    /// What observers see before the first record.
    type Start<'a>: ?Sized;
    /// One record of the run.
    type Record<'a>;
    /// What observers see at the end of a run that did not fail.
    type Summary<'a>: ?Sized;

    /// Whether an observer in an every-N-th mode sees `record` anyway (the replay: an instant
    /// that cannot hold is always drawn). Default: no.
    fn is_notable(record: &Self::Record<'_>) -> bool {
        let _ = record;
        false
    }
}

/// Observes runs of kind `K`.
///
/// # Example
/// ```
/// use stratotether::observe::{Observer, ObserverError};
/// use stratotether::mission::replay::Replay;
/// use stratotether::mission::replay::ReplayInstant;
///
/// /// Counts the instants the system held.
/// #[derive(Default)]
/// struct Held(usize);
///
/// impl Observer<Replay> for Held {
///     fn record(&mut self, instant: &ReplayInstant<'_>) -> Result<(), ObserverError> {
///         self.0 += usize::from(instant.record.solution().is_some());
///         Ok(())
///     }
/// }
/// # let _ = Held::default();
/// ```
pub trait Observer<K: RunKind> {
    /// Before the first record.
    fn start(&mut self, start: &K::Start<'_>) -> Result<(), ObserverError> {
        let _ = start;
        Ok(())
    }

    /// Whether this observer needs the run's detail in its records (the launch screen: every
    /// ascent step's tether solution, kept only for the batch being delivered). Default: no.
    fn wants_detail(&self) -> bool {
        false
    }

    /// One more record.
    fn record(&mut self, record: &K::Record<'_>) -> Result<(), ObserverError>;

    /// The records of one finished batch, in order: by default [`Self::record`] for each. A sink
    /// that can use both cores overrides it (the MCAP log encodes a batch in parallel).
    fn records(&mut self, records: &[K::Record<'_>]) -> Result<(), ObserverError> {
        records.iter().try_for_each(|record| self.record(record))
    }

    /// After the last delivered record: the summary, or `None` when the run failed.
    fn finish(&mut self, summary: Option<&K::Summary<'_>>) -> Result<(), ObserverError> {
        let _ = summary;
        Ok(())
    }
}

/// The observer that does nothing: `&mut ()` where a run needs an observer and nobody watches.
impl<K: RunKind> Observer<K> for () {
    fn record(&mut self, _record: &K::Record<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
}
