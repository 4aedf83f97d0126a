//! Many observers as one, each in its own mode (argmin's `Observers` and `ObserverMode`).

use super::observer::{Observer, ObserverError, RunKind};

/// When a member of [`Observers`] sees a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObserverMode {
    /// Every record (the default).
    #[default]
    Always,
    /// The first record and every N-th after it (N ≥ 1; 1 is every record), and every record the
    /// run calls notable ([`RunKind::is_notable`]). Start and finish are always seen.
    Every(usize),
    /// No record (start and finish still are): a member switched off without rebuilding the list.
    Never,
}

struct Member<'o, K: RunKind> {
    observer: &'o mut dyn Observer<K>,
    mode: ObserverMode,
}

/// A list of observers that is itself an observer: every hook goes to each member in the order
/// they were added, records filtered by the member's mode. `finish` reaches every member even
/// when an earlier one fails; the first error is returned.
pub struct Observers<'o, K: RunKind> {
    members: Vec<Member<'o, K>>,
    /// Records seen so far (the count the every-N-th modes go by).
    seen: usize,
}

impl<K: RunKind> Default for Observers<'_, K> {
    fn default() -> Self {
        Self { members: Vec::new(), seen: 0 }
    }
}

impl<'o, K: RunKind> Observers<'o, K> {
    /// No observers.
    pub fn new() -> Self {
        Self::default()
    }

    /// These observers, each seeing every record.
    pub fn of(observers: Vec<&'o mut dyn Observer<K>>) -> Self {
        let members = observers.into_iter().map(|observer| Member { observer, mode: ObserverMode::Always }).collect();
        Self { members, seen: 0 }
    }

    /// Adds `observer`, seeing every record.
    pub fn push(&mut self, observer: &'o mut dyn Observer<K>) -> &mut Self {
        self.push_with(observer, ObserverMode::Always)
    }

    /// Adds `observer` in `mode`.
    pub fn push_with(&mut self, observer: &'o mut dyn Observer<K>, mode: ObserverMode) -> &mut Self {
        self.members.push(Member { observer, mode });
        self
    }

    /// Adds `observer` if there is one.
    pub fn push_some(&mut self, observer: Option<&'o mut dyn Observer<K>>) -> &mut Self {
        if let Some(observer) = observer {
            self.push(observer);
        }
        self
    }

    /// The number of members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether there are no members.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
}

impl<K: RunKind> Observer<K> for Observers<'_, K> {
    fn start(&mut self, start: &K::Start<'_>) -> Result<(), ObserverError> {
        self.members.iter_mut().try_for_each(|m| m.observer.start(start))
    }

    fn wants_detail(&self) -> bool {
        self.members.iter().any(|m| m.mode != ObserverMode::Never && m.observer.wants_detail())
    }

    fn record(&mut self, record: &K::Record<'_>) -> Result<(), ObserverError> {
        self.records(std::slice::from_ref(record))
    }

    fn records(&mut self, records: &[K::Record<'_>]) -> Result<(), ObserverError> {
        let seen = self.seen;
        self.seen += records.len();
        for member in &mut self.members {
            match member.mode {
                ObserverMode::Always => member.observer.records(records)?,
                ObserverMode::Never => {}
                ObserverMode::Every(n) => {
                    let n = n.max(1);
                    for (k, record) in records.iter().enumerate() {
                        if (seen + k).is_multiple_of(n) || K::is_notable(record) {
                            member.observer.record(record)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self, summary: Option<&K::Summary<'_>>) -> Result<(), ObserverError> {
        let mut first = Ok(());
        for member in &mut self.members {
            let done = member.observer.finish(summary);
            if first.is_ok() {
                first = done;
            }
        }
        first
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run whose records are numbers; multiples of 7 are notable.
    struct Numbers;

    impl RunKind for Numbers {
        type Start<'a> = ();
        type Record<'a> = usize;
        type Summary<'a> = usize;

        fn is_notable(record: &usize) -> bool {
            record.is_multiple_of(7)
        }
    }

    #[derive(Default)]
    struct Journal {
        started: bool,
        seen: Vec<usize>,
        finished: Option<Option<usize>>,
        fail_at: Option<usize>,
    }

    impl Observer<Numbers> for Journal {
        fn start(&mut self, _start: &()) -> Result<(), ObserverError> {
            self.started = true;
            Ok(())
        }

        fn record(&mut self, record: &usize) -> Result<(), ObserverError> {
            if self.fail_at == Some(*record) {
                return Err(format!("cannot take {record}").into());
            }
            self.seen.push(*record);
            Ok(())
        }

        fn finish(&mut self, summary: Option<&usize>) -> Result<(), ObserverError> {
            self.finished = Some(summary.copied());
            Ok(())
        }
    }

    #[test]
    fn each_member_sees_the_records_of_its_mode_across_batches() {
        let (mut all, mut every_5, mut never) = (Journal::default(), Journal::default(), Journal::default());
        {
            let mut observers = Observers::new();
            observers.push(&mut all).push_with(&mut every_5, ObserverMode::Every(5));
            observers.push_with(&mut never, ObserverMode::Never);
            observers.start(&()).unwrap();
            // Batches of uneven sizes: the count runs across them.
            for batch in [0..3, 3..4, 4..12, 12..16] {
                observers.records(&batch.collect::<Vec<_>>()).unwrap();
            }
            observers.finish(Some(&16)).unwrap();
        }
        assert_eq!(all.seen, (0..16).collect::<Vec<_>>());
        assert_eq!(every_5.seen, vec![0, 5, 7, 10, 14, 15], "every 5th and the notable 7 and 14");
        assert!(never.seen.is_empty());
        for j in [&all, &every_5, &never] {
            assert!(j.started);
            assert_eq!(j.finished, Some(Some(16)));
        }
    }

    #[test]
    fn a_failing_member_stops_the_records_and_every_member_still_finishes() {
        let (mut first, mut second) = (Journal { fail_at: Some(2), ..Journal::default() }, Journal::default());
        {
            let mut observers = Observers::new();
            observers.push(&mut first).push(&mut second);
            let error = observers.records(&[0, 1, 2, 3]).unwrap_err();
            assert_eq!(error.to_string(), "cannot take 2");
            observers.finish(None).unwrap();
        }
        assert_eq!(first.seen, vec![0, 1]);
        assert!(second.seen.is_empty(), "the batch stops at the first error");
        assert_eq!((first.finished, second.finished), (Some(None), Some(None)));
    }
}
