//! xorshift64*: a small deterministic generator for the randomized tests, so that a failure is
//! reproducible from the seed. Include with `mod support { pub mod rng; }`.

pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}
