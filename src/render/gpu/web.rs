//! The GPU backend in the browser: wgpu's WebGPU backend (wasm32 only),
//! where every wait is the browser's.
//!
//! In: a [`Gpu`] that [`Gpu::open`] opened on `navigator.gpu` (of the
//! page or of its worker). Out: buffer maps awaited as the browser's
//! promises resolve ([`Gpu::map_read`]; `device.poll` is a no-op on the
//! web).
//! What holds: only the waits differ from the native backend; the
//! generated WGSL, the pipelines, the bind-group layout and the buffers
//! are mod.rs's, the same code. A tile has no time limit here: the page
//! bounds a whole call by stopping its worker.

use std::cell::RefCell;
use std::rc::Rc;
use std::task::{Poll, Waker};
use std::time::Duration;

use super::{runtime, Gpu, GpuError};

impl Gpu {
    /// Maps `slice` for reading once the browser has run what was
    /// submitted before it (its promise resolves then).
    pub(super) async fn map_read(
        &self,
        slice: &wgpu::BufferSlice<'_>,
        _submission: wgpu::SubmissionIndex,
        _limit: Duration,
    ) -> Result<(), GpuError> {
        #[derive(Default)]
        struct Mapping {
            result: Option<Result<(), wgpu::BufferAsyncError>>,
            waker: Option<Waker>,
        }
        let mapping = Rc::new(RefCell::new(Mapping::default()));
        let sink = Rc::clone(&mapping);
        slice.map_async(wgpu::MapMode::Read, move |result| {
            let mut mapping = sink.borrow_mut();
            mapping.result = Some(result);
            if let Some(waker) = mapping.waker.take() {
                waker.wake();
            }
        });
        let result = std::future::poll_fn(|context| {
            let mut mapping = mapping.borrow_mut();
            match mapping.result.take() {
                Some(result) => Poll::Ready(result),
                None => {
                    mapping.waker = Some(context.waker().clone());
                    Poll::Pending
                }
            }
        })
        .await;
        // The device's own word first: it says more than a failed map.
        self.take_uncaptured()?;
        result.map_err(|e| runtime(&e))
    }
}
