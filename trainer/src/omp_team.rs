//! Run a Rust loop on libgomp's thread team: the threads libtorch's element-wise kernels
//! and MKL's products already run on (`train.torch_threads` of them). Threads of our own
//! would start while libgomp's spin after each product and fight them for the cores (the
//! two-thread update got slower with scoped threads); the team's threads pick a region up
//! at once. The entry points (`GOMP_parallel`, `omp_get_thread_num`, ...) are looked up in
//! the process at run time (libtorch loaded libgomp), so nothing new is linked; without
//! them, or with one thread, the loop runs on the caller.

use std::ffi::{c_int, c_uint, c_void, CStr};
use std::ops::Range;
use std::sync::OnceLock;

type Region = unsafe extern "C" fn(*mut c_void);
type Parallel = unsafe extern "C" fn(Region, *mut c_void, c_uint, c_uint);
type Query = unsafe extern "C" fn() -> c_int;

/// libgomp's entry points.
struct Gomp {
    parallel: Parallel,
    thread_num: Query,
    num_threads: Query,
    in_parallel: Query,
}

fn gomp() -> Option<&'static Gomp> {
    static GOMP: OnceLock<Option<Gomp>> = OnceLock::new();
    GOMP.get_or_init(|| {
        let sym = |name: &CStr| {
            // SAFETY: dlsym with a NUL-terminated name; a null result is handled.
            let p = unsafe { libc::dlsym(libc::RTLD_DEFAULT, name.as_ptr()) };
            (!p.is_null()).then_some(p)
        };
        let (p, t, n, i) = (
            sym(c"GOMP_parallel")?,
            sym(c"omp_get_thread_num")?,
            sym(c"omp_get_num_threads")?,
            sym(c"omp_in_parallel")?,
        );
        // SAFETY: these are libgomp's exported functions with these C signatures
        // (libgomp's ABI, stable since GCC 4.9 for GOMP_parallel).
        unsafe {
            Some(Gomp {
                parallel: std::mem::transmute::<*mut c_void, Parallel>(p),
                thread_num: std::mem::transmute::<*mut c_void, Query>(t),
                num_threads: std::mem::transmute::<*mut c_void, Query>(n),
                in_parallel: std::mem::transmute::<*mut c_void, Query>(i),
            })
        }
    })
    .as_ref()
}

/// What one region runs: `f(thread, threads)` on every thread of the team.
struct Job<'a> {
    f: &'a (dyn Fn(usize, usize) + Sync),
    gomp: &'static Gomp,
}

unsafe extern "C" fn run_job(data: *mut c_void) {
    // SAFETY: `data` is the `Job` that `on_team` keeps alive until GOMP_parallel returns.
    let job = unsafe { &*(data as *const Job) };
    // SAFETY: libgomp's functions, called inside its region.
    let (t, n) = unsafe { ((job.gomp.thread_num)(), (job.gomp.num_threads)()) };
    (job.f)(t.max(0) as usize, n.max(1) as usize);
}

/// Run `f(thread, threads)` on up to `threads` threads of libgomp's team (the caller is
/// thread 0), returning when all are done; on the caller alone (`f(0, 1)`) with one
/// thread, inside another parallel region, or without libgomp. `f` must not panic.
pub(crate) fn on_team(threads: usize, f: &(dyn Fn(usize, usize) + Sync)) {
    let Some(g) = gomp().filter(|_| threads > 1) else {
        return f(0, 1);
    };
    // SAFETY: libgomp's function.
    if unsafe { (g.in_parallel)() } != 0 {
        return f(0, 1);
    }
    let job = Job { f, gomp: g };
    // SAFETY: `run_job` reads `job` only during the region, and GOMP_parallel returns
    // after every thread has left it.
    unsafe {
        (g.parallel)(
            run_job,
            &job as *const Job as *mut c_void,
            threads as c_uint,
            0,
        )
    };
}

/// libtorch's thread count (`train.torch_threads`), the team size the kernels ask for.
pub(crate) fn torch_threads() -> usize {
    tch::get_num_threads().max(1) as usize
}

/// Thread `t` of `n`'s share of `0..items`: contiguous, in order, sizes differing by at
/// most one.
pub(crate) fn share(items: usize, t: usize, n: usize) -> Range<usize> {
    (items * t / n)..(items * (t + 1) / n)
}

/// A mutable slice that the team's threads write in disjoint pieces (the kernels' f32
/// outputs, or [`map_on_team`]'s items and results).
pub(crate) struct Pieces<'a, T = f32> {
    ptr: *mut T,
    len: usize,
    _slice: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: threads only ever get disjoint ranges of the slice ([`Pieces::range`]'s
// contract), and `T: Send` lets an element be used on another thread.
unsafe impl<T: Send> Sync for Pieces<'_, T> {}

impl<'a, T> Pieces<'a, T> {
    /// Share `s` out.
    pub(crate) fn new(s: &'a mut [T]) -> Self {
        Pieces {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _slice: std::marker::PhantomData,
        }
    }

    /// Elements `r` of the slice.
    ///
    /// # Safety
    /// No two calls alive at the same time may have overlapping ranges.
    #[allow(clippy::mut_from_ref)]
    pub(crate) unsafe fn range(&self, r: Range<usize>) -> &mut [T] {
        assert!(r.start <= r.end && r.end <= self.len);
        std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.end - r.start)
    }
}

/// `f` of every item on up to `threads` threads of the team, each thread taking the next
/// item not yet taken (the environments' steps differ in cost: a replayed baseline farm
/// halves one), the results in item order.
///
/// For work that runs between the update's regions (the environments' steps): on the
/// team, the threads that take the update's next region are the ones that just ran,
/// already awake, where threads of our own leave libgomp's to sleep and to be woken, and
/// moved between cores, by the next update (`docs/trainer.md`, *Stepping on the team*). A panic in `f` is caught on its thread and raised again on the caller
/// once the region is over, as joining a scoped thread would.
pub(crate) fn map_on_team<T: Send, R: Send>(
    items: &mut [T],
    threads: usize,
    f: &(dyn Fn(&mut T) -> R + Sync),
) -> Vec<R> {
    let len = items.len();
    let mut out: Vec<Option<R>> = (0..len).map(|_| None).collect();
    let panicked: std::sync::Mutex<Option<Box<dyn std::any::Any + Send>>> = Default::default();
    let (inp, outp) = (Pieces::new(items), Pieces::new(&mut out));
    let next = std::sync::atomic::AtomicUsize::new(0);
    on_team(threads.clamp(1, len.max(1)), &|_, _| {
        let run = || loop {
            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if i >= len {
                break;
            }
            // SAFETY: the counter gives item `i` to this thread alone.
            let (item, slot) =
                unsafe { (&mut inp.range(i..i + 1)[0], &mut outp.range(i..i + 1)[0]) };
            *slot = Some(f(item));
        };
        if let Err(p) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)) {
            let mut first = panicked.lock().unwrap_or_else(|e| e.into_inner());
            first.get_or_insert(p);
        }
    });
    if let Some(p) = panicked.into_inner().unwrap_or_else(|e| e.into_inner()) {
        std::panic::resume_unwind(p);
    }
    out.into_iter()
        .map(|r| r.expect("every item is mapped once"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_is_shared_out_once_in_order() {
        for items in [0, 1, 2, 3, 6, 7, 100] {
            for n in 1..5 {
                let all: Vec<usize> = (0..n).flat_map(|t| share(items, t, n)).collect();
                assert_eq!(all, (0..items).collect::<Vec<_>>());
            }
        }
    }

    /// The team's threads write disjoint pieces; with libtorch's two threads, two threads
    /// take part (libtorch's wheel loads libgomp).
    #[test]
    fn a_region_writes_every_piece() {
        assert!(gomp().is_some(), "libgomp's entry points were not found");
        tch::set_num_threads(2);
        let mut out = vec![0f32; 1000];
        let pieces = Pieces::new(&mut out);
        let team = std::sync::atomic::AtomicUsize::new(0);
        on_team(2, &|t, n| {
            team.fetch_max(n, std::sync::atomic::Ordering::Relaxed);
            let r = share(1000, t, n);
            // SAFETY: `share` gives each thread its own range.
            let s = unsafe { pieces.range(r.clone()) };
            for (i, v) in r.zip(s.iter_mut()) {
                *v = i as f32 + 0.5;
            }
        });
        assert!(out.iter().enumerate().all(|(i, &v)| v == i as f32 + 0.5));
        assert_eq!(team.into_inner(), 2);
    }

    /// Every item mapped once, in order, on one to three threads; a panic on a team thread
    /// reaches the caller with its message, after the region.
    #[test]
    fn a_map_on_the_team_keeps_the_order_and_its_panics() {
        tch::set_num_threads(2);
        for threads in 1..4 {
            let mut items: Vec<u64> = (0..15).collect();
            let out = map_on_team(&mut items, threads, &|v| {
                *v += 1;
                *v * 10
            });
            assert_eq!(items, (1..16).collect::<Vec<_>>());
            assert_eq!(out, (1..16).map(|v| v * 10).collect::<Vec<_>>());
        }
        let mut items: Vec<u64> = (0..15).collect();
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            map_on_team(&mut items, 2, &|v| {
                assert!(*v != 12, "item twelve");
            })
        }));
        let p = caught.expect_err("the panic reaches the caller");
        let msg = p
            .downcast_ref::<&str>()
            .copied()
            .or_else(|| p.downcast_ref::<String>().map(String::as_str))
            .unwrap_or("");
        assert!(msg.contains("item twelve"), "{msg}");
    }
}
