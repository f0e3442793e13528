//! The firmware's second-order low-pass filter (`lpf2p`, `filter.h:50-62`):
//! a Butterworth low pass, `H(s) = 1 / (s^2/w^2 + sqrt(2) s/w + 1)`, made
//! discrete by the bilinear transform with the cutoff prewarped, and run in
//! direct form II, in f32. The firmware filters the gyro (80 Hz at 1 kHz,
//! `sensors_bmi088_bmp3xx.c:140,546`) and the accelerometer with it, and its
//! PID objects filter their derivative terms with it (`pid.c:54`).

/// One channel of the filter: its coefficients and its two delay elements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lpf2p {
    b0: f32,
    b1: f32,
    b2: f32,
    a1: f32,
    a2: f32,
    delay1: f32,
    delay2: f32,
}

impl Lpf2p {
    /// A filter sampled at `sample_hz` with its -3 dB point at `cutoff_hz`,
    /// at rest. With `w = tan(pi / (fs / fc))` and `c = 1 + sqrt(2) w + w^2`
    /// (`filter.c:76-78`, where `sqrt(2)` is written `2 cos(pi/4)`):
    /// `b0 = b2 = w^2 / c`, `b1 = 2 b0`, `a1 = 2 (w^2 - 1) / c`,
    /// `a2 = (1 - sqrt(2) w + w^2) / c` (`filter.c:79-83`). A cutoff at or
    /// below 0 leaves the filter unset in the firmware (`filter.c:67`);
    /// here it passes the input through unchanged.
    pub fn new(sample_hz: f32, cutoff_hz: f32) -> Self {
        if cutoff_hz <= 0.0 {
            return Lpf2p {
                b0: 1.0,
                b1: 0.0,
                b2: 0.0,
                a1: 0.0,
                a2: 0.0,
                delay1: 0.0,
                delay2: 0.0,
            };
        }
        let ratio = sample_hz / cutoff_hz;
        // `black_box`: the C library's `tanf`, as the firmware calls it at
        // run time; with constant arguments the compiler would fold `tan`
        // itself, to a value that can differ in the last bits.
        let w = std::hint::black_box(std::f32::consts::PI / ratio).tan();
        let root2 = 2.0 * (std::f32::consts::PI / 4.0).cos();
        let c = 1.0 + root2 * w + w * w;
        let b0 = w * w / c;
        Lpf2p {
            b0,
            b1: 2.0 * b0,
            b2: b0,
            a1: 2.0 * (w * w - 1.0) / c,
            a2: (1.0 - root2 * w + w * w) / c,
            delay1: 0.0,
            delay2: 0.0,
        }
    }

    /// The next output for the input `sample`. A non-finite intermediate
    /// is replaced by the sample itself, so that one bad reading does not
    /// stay in the delay line (`filter.c:91-94`).
    #[inline]
    pub fn apply(&mut self, sample: f32) -> f32 {
        let mut delay0 = sample - self.delay1 * self.a1 - self.delay2 * self.a2;
        if !delay0.is_finite() {
            delay0 = sample;
        }
        let output = delay0 * self.b0 + self.delay1 * self.b1 + self.delay2 * self.b2;
        self.delay2 = self.delay1;
        self.delay1 = delay0;
        output
    }

    /// Sets the delay line to the steady state of a constant `sample`
    /// (`sample / (b0 + b1 + b2)` in both elements, `filter.c:105-107`) and
    /// filters it once.
    pub fn reset(&mut self, sample: f32) -> f32 {
        let steady = sample / (self.b0 + self.b1 + self.b2);
        self.delay1 = steady;
        self.delay2 = steady;
        self.apply(sample)
    }
}

#[cfg(test)]
mod tests {
    use super::Lpf2p;

    /// The firmware's own outputs (`tools/crazyflie/record_lpf2p.c`): four
    /// filters (80 and 30 Hz at 1 kHz, 20 Hz at 500 and at 100 Hz) fed 0,
    /// a step to 100 and a sine on it, one of them a NaN; then a reset to
    /// a steady 12.5.
    const RECORDED: &str = include_str!("../../../tests/data/crazyflie/lpf2p.csv");

    #[test]
    fn the_filter_gives_the_firmware_s_outputs_to_the_last_bit() {
        let mut filter = None;
        let mut last_case = None;
        let mut rows = 0;
        for line in RECORDED.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let num = |i: usize| f[i].parse::<f32>().unwrap();
            let case = f[0];
            if last_case != Some(case) {
                filter = Some(Lpf2p::new(num(1), num(2)));
                last_case = Some(case);
            }
            let filter = filter.as_mut().unwrap();
            let got = if case == "4" && f[3] == "0" {
                filter.reset(num(4))
            } else {
                filter.apply(num(4))
            };
            assert_eq!(got.to_bits(), num(5).to_bits(), "row {line}");
            rows += 1;
        }
        assert_eq!(rows, 165);
    }

    #[test]
    fn the_filter_has_unit_gain_at_rest_and_passes_all_without_a_cutoff() {
        let mut filter = Lpf2p::new(1000.0, 80.0);
        let settled = (0..2000).map(|_| filter.apply(3.0)).last().unwrap();
        assert!((settled - 3.0).abs() < 1e-5, "{settled}");
        let mut none = Lpf2p::new(1000.0, 0.0);
        assert_eq!(none.apply(7.25), 7.25);
        assert_eq!(none.apply(-1.5), -1.5);
    }
}
