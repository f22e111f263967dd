//! # burn-flat — networks whose parameters live in one flat host vector, trained through burn
//!
//! The PPO learner (`microbot-rl`) and the learned partial models (`context-ensemble`) share one
//! design: every parameter of a network lives in a single `Vec<f32>` on the host, `θ`. For each
//! minibatch the layers are uploaded to burn as tensors that require gradients, burn builds the
//! forward pass and back-propagates the loss, the gradients are moved back into one flat vector
//! `g` laid out as `θ`, and the optimiser is a plain loop over the two slices. Keeping `θ` flat
//! makes global gradient clipping, Adam and checkpoints loops over one slice, and host-side
//! inference needs no tensor at all.
//!
//! This crate is that plumbing, written once:
//!
//! * [`Backend`] and [`device`]: which burn CPU backend trains the networks (`ndarray`, the
//!   default, or `flex` with this crate's `flex` feature), as an autodiff device;
//! * [`upload`] and [`download`]: a slice of `θ` as a tensor that requires a gradient, and its
//!   gradient moved out of burn's map into the matching slice of `g`;
//! * [`Adam`]: Kingma & Ba's optimiser with PyTorch's bias correction, flushing moments that
//!   underflow to subnormal numbers (see its documentation for the measured reason), and
//!   [`clip_global_norm`], PyTorch's `clip_grad_norm_`;
//! * [`affine_row`]: a dense layer on one row on the host (inference without tensors), its
//!   outputs summed in the textbook order with the partial sums kept in registers.
//!
//! ```
//! use burn_flat::{Adam, AdamSlots, Backend, device, download, upload};
//! let dev = device(Backend::Ndarray).unwrap();
//! // θ = (w₀, w₁); loss = Σ wᵢ², gradient 2w.
//! let mut theta = vec![0.5f32, -1.0];
//! let w = upload::<1>(&theta, [2], &dev);
//! let mut grads = (w.clone() * w.clone()).sum().backward();
//! let mut g = vec![0.0f32; 2];
//! download(&w, &mut grads, &mut g);
//! assert_eq!(g, [1.0, -2.0]);
//! let (mut m, mut v, mut t) = (vec![0.0f32; 2], vec![0.0f32; 2], 0u64);
//! Adam::PYTORCH.step(&mut theta, &g, AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 0.1);
//! assert!(theta[0] < 0.5 && theta[1] > -1.0); // both move against the gradient
//! ```

use burn::tensor::{Device, Gradients, Tensor, TensorData};
use serde::{Deserialize, Serialize};

mod adam;
mod dense;

pub use adam::{Adam, AdamSlots, clip_global_norm};
pub use dense::affine_row;

/// Which burn CPU backend trains the networks (serialised as `ndarray` or `flex`).
///
/// ```
/// use burn_flat::Backend;
/// assert_eq!(Backend::default(), Backend::Ndarray);
/// assert!(Backend::Ndarray.is_available(), "always built");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// burn's ndarray backend (always built; the default).
    #[default]
    Ndarray,
    /// burn's flex backend (needs the cargo feature `flex` of this crate, or of a crate that
    /// forwards it).
    Flex,
}

impl Backend {
    /// Whether this build can run the backend (`flex` needs the `flex` feature).
    ///
    /// ```
    /// assert!(burn_flat::Backend::Ndarray.is_available());
    /// ```
    pub fn is_available(self) -> bool {
        match self {
            Backend::Ndarray => true,
            Backend::Flex => cfg!(feature = "flex"),
        }
    }
}

impl Backend {
    /// The backend as one this build can run, or why not: what a parameter check keeps, so
    /// that the device it names needs no second check ([`AvailableBackend::device`]).
    ///
    /// ```
    /// let ndarray = burn_flat::Backend::Ndarray.available().unwrap();
    /// assert_eq!(ndarray.backend(), burn_flat::Backend::Ndarray);
    /// assert_eq!(burn_flat::Backend::Flex.available().is_ok(), burn_flat::Backend::Flex.is_available());
    /// ```
    ///
    /// # Errors
    /// [`Unavailable`] for `flex` in a build without the `flex` feature.
    pub fn available(self) -> Result<AvailableBackend, Unavailable> {
        match self {
            Backend::Ndarray => Ok(AvailableBackend(Built::Ndarray)),
            #[cfg(feature = "flex")]
            Backend::Flex => Ok(AvailableBackend(Built::Flex)),
            #[cfg(not(feature = "flex"))]
            Backend::Flex => Err(Unavailable(self)),
        }
    }
}

/// A backend this build can run ([`Backend::available`]): its devices are infallible. It holds
/// no device, only which one, so it is `Copy` and goes to any thread; the device is made where
/// it is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AvailableBackend(Built);

/// The backends of this build (a type without the variants a build lacks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Built {
    Ndarray,
    #[cfg(feature = "flex")]
    Flex,
}

impl AvailableBackend {
    /// Which backend it is.
    pub fn backend(self) -> Backend {
        match self.0 {
            Built::Ndarray => Backend::Ndarray,
            #[cfg(feature = "flex")]
            Built::Flex => Backend::Flex,
        }
    }
    /// Its autodiff device ([`device`]).
    pub fn device(self) -> Device {
        self.plain_device().autodiff()
    }
    /// Its plain device ([`plain_device`]; ndarray stays the default, see [`device`]).
    #[allow(deprecated)]
    pub fn plain_device(self) -> Device {
        match self.0 {
            Built::Ndarray => Device::ndarray(),
            #[cfg(feature = "flex")]
            Built::Flex => Device::flex(),
        }
    }
}

/// The backend is not built into this program (the message names the feature to enable).
///
/// ```
/// use burn_flat::{Backend, Unavailable};
/// let e = Unavailable(Backend::Flex);
/// assert_eq!(e.to_string(), "the Flex backend needs the cargo feature `flex`");
/// assert_eq!(burn_flat::device(Backend::Flex).err().is_some(), !Backend::Flex.is_available());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unavailable(pub Backend);

impl std::fmt::Display for Unavailable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the {:?} backend needs the cargo feature `flex`", self.0)
    }
}

impl std::error::Error for Unavailable {}

/// The autodiff device of `backend`.
///
/// burn 0.22 marks ndarray deprecated in favour of flex; ndarray stays the default here (it is
/// the measured, stable path) and flex one setting away.
///
/// ```
/// let dev = burn_flat::device(burn_flat::Backend::Ndarray).unwrap();
/// let w = burn_flat::upload::<1>(&[3.0], [1], &dev);
/// let mut grads = (w.clone() * w.clone()).sum().backward();
/// let mut g = [0.0f32];
/// burn_flat::download(&w, &mut grads, &mut g);
/// assert_eq!(g, [6.0], "an autodiff device: d(w²)/dw = 2w");
/// ```
///
/// # Errors
/// [`Unavailable`] for `flex` in a build without the `flex` feature.
#[allow(deprecated)]
pub fn device(backend: Backend) -> Result<Device, Unavailable> {
    plain_device(backend).map(|d| d.autodiff())
}

/// The plain (non-autodiff) device of `backend`: for networks whose backward pass the caller
/// writes out itself with the backend's operations (no graph is recorded).
///
/// ```
/// let dev = burn_flat::plain_device(burn_flat::Backend::Ndarray).unwrap();
/// let t = burn_flat::constant::<1>(&[1.0, 2.0], [2], &dev);
/// assert_eq!(t.sum().into_scalar::<f32>(), 3.0);
/// ```
///
/// # Errors
/// [`Unavailable`] for `flex` in a build without the `flex` feature.
#[allow(deprecated)]
pub fn plain_device(backend: Backend) -> Result<Device, Unavailable> {
    backend.available().map(AvailableBackend::plain_device)
}

/// `values` as a tensor of `shape` on `device` that records no gradient.
///
/// ```
/// let dev = burn_flat::plain_device(burn_flat::Backend::Ndarray).unwrap();
/// let t = burn_flat::constant::<2>(&[1.0, 2.0, 3.0, 4.0], [2, 2], &dev);
/// assert_eq!(t.dims(), [2, 2]);
/// ```
///
/// # Panics
/// If `values.len()` is not the product of `shape` (a layout error of the caller).
pub fn constant<const D: usize>(values: &[f32], shape: [usize; D], device: &Device) -> Tensor<D> {
    Tensor::<D>::from_data(TensorData::new(values.to_vec(), shape), device)
}

/// Copy a tensor's values into `out` (row-major), as a gradient computed by hand is written
/// into its slice of `g`.
///
/// ```
/// let dev = burn_flat::plain_device(burn_flat::Backend::Ndarray).unwrap();
/// let t = burn_flat::constant::<1>(&[1.0, 2.0], [2], &dev) * 3.0;
/// let mut out = [0.0f32; 3];
/// burn_flat::write_into(t, &mut out);
/// assert_eq!(out, [3.0, 6.0, 0.0]);
/// ```
///
/// # Panics
/// If `out` is shorter than the tensor (a layout error of the caller).
pub fn write_into<const D: usize>(t: Tensor<D>, out: &mut [f32]) {
    let data = t.into_data();
    let v = data.as_slice::<f32>().expect("f32 values");
    out[..v.len()].copy_from_slice(v);
}

/// `values` (a slice of `θ`) as a tensor of `shape` on `device` that requires a gradient.
///
/// ```
/// let dev = burn_flat::device(burn_flat::Backend::Ndarray).unwrap();
/// let theta = [0.5f32, -1.0, 2.0];
/// let w = burn_flat::upload::<1>(&theta[1..], [2], &dev);
/// assert!(w.is_require_grad());
/// ```
///
/// # Panics
/// If `values.len()` is not the product of `shape` (a layout error of the caller).
pub fn upload<const D: usize>(values: &[f32], shape: [usize; D], device: &Device) -> Tensor<D> {
    constant(values, shape, device).require_grad()
}

/// Move the gradient of `param` out of `grads` into `out` (the slice of `g` laid out as the
/// parameter's slice of `θ`). A parameter that received no gradient leaves `out` unchanged.
///
/// Taking each gradient out of the map, rather than reading a shared copy, lets the backend hand
/// over its buffer without an element-by-element copy (≈ 10 % of a PPO training step, measured).
///
/// ```
/// let dev = burn_flat::device(burn_flat::Backend::Ndarray).unwrap();
/// let (a, b) = (burn_flat::upload::<1>(&[2.0], [1], &dev), burn_flat::upload::<1>(&[5.0], [1], &dev));
/// let mut grads = (a.clone() * 4.0).sum().backward(); // b takes no part
/// let mut g = [9.0f32; 2];
/// burn_flat::download(&a, &mut grads, &mut g[..1]);
/// burn_flat::download(&b, &mut grads, &mut g[1..]);
/// assert_eq!(g, [4.0, 9.0], "a's gradient written, b's slice left as it was");
/// ```
///
/// # Panics
/// If `out` is shorter than the gradient (a layout error of the caller).
pub fn download<const D: usize>(param: &Tensor<D>, grads: &mut Gradients, out: &mut [f32]) {
    if let Some(g) = param.grad_remove(grads) {
        write_into(g, out);
    }
}
