//! Replays the embedded SCADA trace through one controller per turbine and prints every
//! command's bits over semihosting, one line per (step, turbine):
//! `C <step> <turbine> <yaw_offset_deg f32 bits, hex> <status> <action f32 bits, hex>`.
//! Exits QEMU with 0 on success (codes in `wakesteer_firmware_example::code`).
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::hio;
use panic_semihosting as _;
use wakesteer_firmware_example::{code, exit, Trace, POLICY, TRACE};
use wakesteer_runtime::{Controller, ControllerError, Policy, MAX_ACTORS};

/// Output buffer: semihosting calls are slow, so lines are written in batches.
struct Out {
    buf: [u8; 4096],
    len: usize,
    stream: Option<hio::HostStream>,
}

impl Out {
    fn flush(&mut self) {
        if let Some(s) = self.stream.as_mut() {
            let _ = s.write_all(&self.buf[..self.len]);
        }
        self.len = 0;
    }
    fn byte(&mut self, b: u8) {
        if self.len == self.buf.len() {
            self.flush();
        }
        self.buf[self.len] = b;
        self.len += 1;
    }
    fn str(&mut self, s: &str) {
        for &b in s.as_bytes() {
            self.byte(b);
        }
    }
    fn dec(&mut self, mut v: u32) {
        let mut d = [0u8; 10];
        let mut n = 0;
        loop {
            d[n] = b'0' + (v % 10) as u8;
            n += 1;
            v /= 10;
            if v == 0 {
                break;
            }
        }
        while n > 0 {
            n -= 1;
            self.byte(d[n]);
        }
    }
    fn hex(&mut self, v: u32) {
        for i in (0..8).rev() {
            let nib = ((v >> (4 * i)) & 0xf) as u8;
            self.byte(if nib < 10 {
                b'0' + nib
            } else {
                b'a' + nib - 10
            });
        }
    }
}

#[entry]
fn main() -> ! {
    let mut out = Out {
        buf: [0; 4096],
        len: 0,
        stream: hio::hstdout().ok(),
    };
    let policy = match Policy::from_bytes(&POLICY.0) {
        Ok(p) => p,
        Err(_) => {
            out.str("ERROR policy rejected\n");
            out.flush();
            exit(code::BAD_POLICY)
        }
    };
    let Some(trace) = Trace::parse(&TRACE.0) else {
        out.str("ERROR trace malformed\n");
        out.flush();
        exit(code::BAD_TRACE)
    };
    let mut ctrls: [Option<Controller>; MAX_ACTORS] = Default::default();
    for (t, slot) in ctrls.iter_mut().enumerate().take(trace.n_turbines) {
        match Controller::new(&policy, t as u8) {
            Ok(c) => *slot = Some(c),
            Err(ControllerError::NotAPolicy { .. }) => {
                out.str("ERROR not a yaw policy\n");
                out.flush();
                exit(code::NOT_A_POLICY)
            }
            Err(_) => {
                out.str("ERROR no actor for a trace column\n");
                out.flush();
                exit(code::NO_ACTOR)
            }
        }
    }
    out.str("BEGIN ");
    out.dec(trace.n_samples as u32);
    out.byte(b' ');
    out.dec(trace.n_turbines as u32);
    out.byte(b'\n');
    for k in 0..trace.n_samples {
        for (t, c) in ctrls.iter_mut().enumerate().take(trace.n_turbines) {
            let Some(c) = c.as_mut() else { continue };
            let cmd = c.step(&trace.sample(k, t));
            out.str("C ");
            out.dec(k as u32);
            out.byte(b' ');
            out.dec(t as u32);
            out.byte(b' ');
            out.hex(cmd.yaw_offset_deg.to_bits());
            out.byte(b' ');
            out.dec(cmd.status as u32);
            out.byte(b' ');
            out.hex(cmd.action.to_bits());
            out.byte(b'\n');
        }
    }
    out.str("END\n");
    out.flush();
    exit(code::OK)
}
