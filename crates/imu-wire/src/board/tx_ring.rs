//! The UART transmit ring: the encoder puts whole frames in, the UART takes bytes out whenever its
//! FIFO has room (between and during I2C transfers and while idle), so sending never holds up
//! sampling. A frame that does not fit is dropped whole; its sequence number was already taken,
//! so the receiver sees the loss as a sequence gap instead of a torn frame.

/// A byte ring of `N` bytes holding whole frames.
#[derive(Debug, Clone)]
pub struct TxRing<const N: usize> {
    buf: [u8; N],
    /// Index of the oldest byte.
    head: usize,
    /// Bytes queued.
    len: usize,
    /// Frames dropped because the ring was full.
    dropped: u32,
}

impl<const N: usize> Default for TxRing<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> TxRing<N> {
    /// An empty ring.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            head: 0,
            len: 0,
            dropped: 0,
        }
    }

    /// Queues `frame` whole, or drops it whole (counted) if it does not fit. Returns true if queued.
    pub fn push_frame(&mut self, frame: &[u8]) -> bool {
        if frame.len() > N - self.len {
            self.dropped = self.dropped.wrapping_add(1);
            return false;
        }
        for &b in frame {
            self.buf[(self.head + self.len) % N] = b;
            self.len += 1;
        }
        true
    }

    /// The oldest queued byte.
    pub fn peek(&self) -> Option<u8> {
        (self.len > 0).then(|| self.buf[self.head])
    }

    /// Removes the oldest queued byte (after the UART took it).
    pub fn pop(&mut self) {
        if self.len > 0 {
            self.head = (self.head + 1) % N;
            self.len -= 1;
        }
    }

    /// Bytes queued.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if nothing is queued.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Frames dropped so far because the ring was full.
    pub fn dropped(&self) -> u32 {
        self.dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_frames_in_order_across_the_wrap() {
        let mut r = TxRing::<64>::new();
        let frame: [u8; 31] = core::array::from_fn(|i| i as u8);
        assert!(r.push_frame(&frame) && r.push_frame(&frame));
        assert_eq!(r.len(), 62);
        assert!(!r.push_frame(&frame), "31 bytes do not fit in the 2 left");
        assert!(r.push_frame(&[0xAA, 0xBB]), "2 bytes do");
        assert_eq!(r.dropped(), 1);
        let mut out = [0u8; 64];
        for o in out.iter_mut() {
            *o = r.peek().unwrap();
            r.pop();
        }
        assert!(r.is_empty() && r.peek().is_none());
        assert_eq!(&out[..31], &frame);
        assert_eq!(&out[31..62], &frame);
        assert_eq!(&out[62..], &[0xAA, 0xBB]);
        // 64 pops brought head back to 0; queue 62, take 40, then a frame wraps past the end
        assert!(r.push_frame(&frame) && r.push_frame(&frame));
        for _ in 0..40 {
            r.pop();
        }
        assert!(r.push_frame(&frame), "22 queued + 31 fit in 64");
        assert!(!r.push_frame(&frame));
        let got: [u8; 53] = core::array::from_fn(|_| {
            let b = r.peek().unwrap();
            r.pop();
            b
        });
        assert_eq!(&got[..22], &frame[9..]);
        assert_eq!(&got[22..], &frame);
        assert_eq!(r.len(), 0);
    }
}
