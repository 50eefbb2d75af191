//! The app's status messages (board status, disconnects, recording and library notes), shown on every
//! screen: a message repeated in a row is one line with a count, and messages carry the cause they are
//! about, so they are cleared when that cause is gone (a new source connected, a new recording started).

/// What a message is about; messages of a topic are cleared when its cause is gone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// The source: connect, picker, unplug, board status. Cleared when a source starts streaming.
    Source,
    /// The recording: rejected samples, a recording stopped by a source change. Cleared by a new recording.
    Recording,
    /// Anything else (share-link import, storage); stays until dismissed or pushed out.
    Other,
}

/// One line: the text, how many times it came in a row, and its topic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// Stable within a log: the dismiss button names the message by it.
    pub id: u64,
    pub text: String,
    /// Times it was reported in a row (shown as "x 3" when above 1).
    pub count: u32,
    pub topic: Topic,
}

impl Message {
    /// The line as shown: the text, and "(3 times)" when repeated.
    pub fn line(&self) -> String {
        if self.count > 1 {
            format!("{} ({} times)", self.text, self.count)
        } else {
            self.text.clone()
        }
    }
}

/// The messages on screen, newest last, at most `max`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MessageLog {
    pub items: Vec<Message>,
    next_id: u64,
}

impl MessageLog {
    /// Adds `text`: the same text as an earlier line still shown counts there (and moves it to the end),
    /// otherwise a new line; the oldest lines go beyond `max`.
    pub fn push(&mut self, topic: Topic, text: String, max: usize) {
        if let Some(i) = self
            .items
            .iter()
            .position(|m| m.text == text && m.topic == topic)
        {
            let mut m = self.items.remove(i);
            m.count = m.count.saturating_add(1);
            self.items.push(m);
            return;
        }
        self.next_id += 1;
        self.items.push(Message {
            id: self.next_id,
            text,
            count: 1,
            topic,
        });
        let extra = self.items.len().saturating_sub(max);
        self.items.drain(..extra);
    }

    /// Removes every message about `topic` (its cause is gone).
    pub fn clear(&mut self, topic: Topic) {
        self.items.retain(|m| m.topic != topic);
    }

    /// Removes one message (the user dismissed it).
    pub fn dismiss(&mut self, id: u64) {
        self.items.retain(|m| m.id != id);
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeats_fold_into_one_line_with_a_count() {
        let mut log = MessageLog::default();
        let flood =
            "a sample was left out of the recording: timestamps must be strictly increasing";
        for _ in 0..250 {
            log.push(Topic::Recording, flood.into(), 8);
        }
        assert_eq!(log.len(), 1);
        assert_eq!(log.items[0].count, 250);
        assert_eq!(log.items[0].line(), format!("{flood} (250 times)"));
        log.push(Topic::Other, "imported cal-3".into(), 8);
        // The same text again counts on its old line, which becomes the newest.
        log.push(Topic::Recording, flood.into(), 8);
        assert_eq!(log.len(), 2);
        assert_eq!(log.items[1].count, 251);
        assert_eq!(log.items[0].line(), "imported cal-3");
    }

    #[test]
    fn keeps_the_newest_and_clears_by_cause() {
        let mut log = MessageLog::default();
        for i in 0..10 {
            log.push(Topic::Source, format!("status {i}"), 8);
        }
        assert_eq!(log.len(), 8);
        assert_eq!(log.items[0].text, "status 2");
        log.push(Topic::Recording, "recording stopped".into(), 8);
        log.clear(Topic::Source);
        assert_eq!(log.len(), 1);
        assert_eq!(log.items[0].text, "recording stopped");
        let id = log.items[0].id;
        log.dismiss(id + 1);
        assert_eq!(log.len(), 1);
        log.dismiss(id);
        assert!(log.is_empty());
    }
}
