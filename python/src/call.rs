//! The calling convention of the table's methods (`dynamics.rs`, `lagrange.rs`): vectorcall
//! methods registered on the class by hand, their arguments parsed without decoding keywords,
//! and one state's vectors read without numpy's conversions.
//!
//! Under abi3 for CPython 3.9 PyO3 defines every method with a tuple and a dict
//! (`METH_VARARGS | METH_KEYWORDS`: the stable ABI lists `METH_FASTCALL` from 3.10 only), and its
//! parser decodes each keyword to UTF-8 (a new bytes object per keyword before 3.10): a call with
//! `friction="none"` cost 0.3 µs more than without, as much as the UR5's whole RNEA. The table's
//! methods are therefore `METH_FASTCALL | METH_KEYWORDS` method descriptors made here
//! ([`register`]): CPython passes the arguments as an array and the keyword names as a tuple of
//! (interned) str, no tuple or dict is built, and [`parse`] matches the names with
//! `PyUnicode_CompareWithASCIIString`. The calling convention is CPython's own since 3.7 (PEP
//! 590 made it public in 3.8, the stable ABI took it in 3.10, unchanged); `.ci/run` runs the
//! wheel's tests on 3.9 too. A method's docstring starts with its signature (`name($self, q,
//! ...)\n--\n\n`), which `inspect.signature`, `help` and `mypy.stubtest` read.
//!
//! [`read_vector`] reads a float64 numpy vector in place when it is contiguous and gathers it
//! from its strides otherwise (a row of a Fortran-ordered batch, `Q[:, ::2]`, ...), so that one
//! state given as numpy vectors never goes through numpy's array conversion.

use crate::errors::invalid;
use numpy::npyffi::{self, NPY_TYPES};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyType};
use std::ffi::CStr;
use std::os::raw::c_int;

/// A NUL-terminated name from an identifier, at compile time.
macro_rules! c_name {
    ($p:ident) => {
        match std::ffi::CStr::from_bytes_with_nul(concat!(stringify!($p), "\0").as_bytes()) {
            Ok(c) => c,
            Err(_) => panic!("a name with a NUL"),
        }
    };
}
pub(crate) use c_name;

/// The rows `fn name(required..; optional..; *keyword_only..) "signature" => |this, py| body;`
/// of a table as the array `$rows` of [`crate::call::Row`]s, each a vectorcall method of
/// `$class` (registered by [`crate::call::register`]) that parses its arguments by
/// [`crate::call::method`] into variables named as the parameters (`&Bound` for the required
/// ones, `Option<Bound>` for the others) and returns `body` (a `PyResult` of anything Python can
/// take). The docstring is the signature, then the row's doc comment.
macro_rules! table {
    ($class:ty, $rows:ident; $(
        $(#[doc = $doc:literal])*
        fn $name:ident($($p:ident),*; $($o:ident),*; *$($k:ident),*) $sig:literal => |$this:ident, $py:ident| $body:expr;
    )*) => {
        /// The table's methods, for [`crate::call::register`].
        pub(crate) const $rows: &[$crate::call::Row] = &[$(
            $crate::call::Row {
                name: $crate::call::c_name!($name),
                doc: match std::ffi::CStr::from_bytes_with_nul(
                    concat!(stringify!($name), $sig, "\n--\n\n", $($doc, "\n",)* "\0").as_bytes(),
                ) {
                    Ok(c) => c,
                    Err(_) => panic!("a docstring with a NUL"),
                },
                method: {
                    #[allow(unsafe_code)]
                    unsafe extern "C" fn $name(
                        slf: *mut pyo3::ffi::PyObject,
                        args: *const *mut pyo3::ffi::PyObject,
                        nargs: pyo3::ffi::Py_ssize_t,
                        kwnames: *mut pyo3::ffi::PyObject,
                    ) -> *mut pyo3::ffi::PyObject {
                        const POSITIONAL: &[&std::ffi::CStr] =
                            &[$($crate::call::c_name!($p),)* $($crate::call::c_name!($o),)*];
                        const KEYWORD: &[&std::ffi::CStr] = &[$($crate::call::c_name!($k),)*];
                        const N: usize = POSITIONAL.len() + KEYWORD.len();
                        static INTERNED: pyo3::sync::PyOnceLock<Vec<Py<pyo3::types::PyString>>> =
                            pyo3::sync::PyOnceLock::new();
                        static PARAMS: $crate::call::Params = $crate::call::Params {
                            name: stringify!($name),
                            positional: POSITIONAL,
                            required: [$(stringify!($p)),*].len(),
                            keyword_only: KEYWORD,
                            interned: &INTERNED,
                        };
                        // SAFETY: CPython calls this as a METH_FASTCALL | METH_KEYWORDS method of
                        // the class it was registered on, with the GIL held.
                        unsafe {
                            $crate::call::method::<$class, N, _>(slf, args, nargs, kwnames, &PARAMS, |$this, $py, [$($p,)* $($o,)* $($k,)*]| {
                                $(let $p = $crate::call::required(&$p, stringify!($p))?;)*
                                pyo3::IntoPyObjectExt::into_bound_py_any($body?, $py)
                            })
                        }
                    }
                    $name
                },
            },
        )*];
    };
}
pub(crate) use table;

/// A method's parameters: positional-or-keyword ones (`required` of them without a default),
/// then keyword-only ones.
pub struct Params {
    /// The method's name, for messages.
    pub name: &'static str,
    /// Positional-or-keyword parameters, in order.
    pub positional: &'static [&'static CStr],
    /// How many of `positional` have no default.
    pub required: usize,
    /// Keyword-only parameters.
    pub keyword_only: &'static [&'static CStr],
    /// Every parameter's name as an interned str, made on the first keyword call.
    pub interned: &'static pyo3::sync::PyOnceLock<Vec<Py<PyString>>>,
}

/// A vectorcall method: `(self, args, nargs, kwnames)` (`PyCFunctionFastWithKeywords`).
pub type FastMethod = unsafe extern "C" fn(
    *mut ffi::PyObject,
    *const *mut ffi::PyObject,
    ffi::Py_ssize_t,
    *mut ffi::PyObject,
) -> *mut ffi::PyObject;

/// One method of a table: its name, its docstring (signature first) and its function.
pub struct Row {
    /// The method's name.
    pub name: &'static CStr,
    /// `name($self, ...)\n--\n\n` and the docstring.
    pub doc: &'static CStr,
    /// The function.
    pub method: FastMethod,
}

/// `METH_FASTCALL` (0x0080, CPython's `methodobject.h`; pyo3-ffi hides it under abi3 < 3.10).
const METH_FASTCALL: c_int = 0x0080;

/// Adds every row to the class `ty` as a `METH_FASTCALL | METH_KEYWORDS` method descriptor.
/// The method definitions live as long as the process (CPython keeps pointers to them).
#[allow(unsafe_code)]
pub fn register(ty: &Bound<'_, PyType>, rows: &[Row]) -> PyResult<()> {
    let py = ty.py();
    for row in rows {
        // SAFETY: CPython calls `ml_meth` with the signature that METH_FASTCALL | METH_KEYWORDS
        // names, which is `FastMethod`'s; the union field only stores the pointer.
        let meth = unsafe {
            ffi::PyMethodDefPointer {
                PyCFunctionWithKeywords: std::mem::transmute::<FastMethod, ffi::PyCFunctionWithKeywords>(
                    row.method,
                ),
            }
        };
        let def = Box::leak(Box::new(ffi::PyMethodDef {
            ml_name: row.name.as_ptr(),
            ml_meth: meth,
            ml_flags: METH_FASTCALL | ffi::METH_KEYWORDS,
            ml_doc: row.doc.as_ptr(),
        }));
        // SAFETY: a live type object and a method definition that is never freed.
        let descr =
            unsafe { Bound::from_owned_ptr_or_err(py, ffi::PyDescr_NewMethod(ty.as_type_ptr(), def))? };
        ty.setattr(row.name.to_str().map_err(|e| invalid(e.to_string()))?, descr)?;
    }
    Ok(())
}

/// The body of every table method: `self` as `&T`, the arguments by [`parse`], `body`'s result
/// or its error set as Python's (a panic becomes `pyo3.PanicException`, never an abort).
///
/// # Safety
/// Called by CPython as a `METH_FASTCALL | METH_KEYWORDS` method of `T`'s type, with the GIL
/// held: `args` holds `nargs` positional arguments then one value per name of `kwnames` (a
/// tuple of str, or null).
#[allow(unsafe_code)]
pub unsafe fn method<T, const N: usize, F>(
    slf: *mut ffi::PyObject,
    args: *const *mut ffi::PyObject,
    nargs: ffi::Py_ssize_t,
    kwnames: *mut ffi::PyObject,
    params: &Params,
    body: F,
) -> *mut ffi::PyObject
where
    T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync,
    F: for<'py> FnOnce(&T, Python<'py>, [Option<Bound<'py, PyAny>>; N]) -> PyResult<Bound<'py, PyAny>>,
{
    // SAFETY: CPython holds the GIL while it calls a method.
    let py = unsafe { Python::assume_attached() };
    let run = std::panic::AssertUnwindSafe(|| -> PyResult<*mut ffi::PyObject> {
        // SAFETY: `slf` is the method's object, a live reference for the call.
        let slf = unsafe { Bound::from_borrowed_ptr(py, slf) };
        let this = slf.cast::<T>().map_err(|e| PyTypeError::new_err(e.to_string()))?;
        // SAFETY: the caller's contract.
        let parsed = unsafe { parse::<N>(py, params, args, nargs, kwnames)? };
        Ok(body(this.get(), py, parsed)?.into_ptr())
    });
    match std::panic::catch_unwind(run) {
        Ok(Ok(result)) => result,
        Ok(Err(e)) => {
            e.restore(py);
            std::ptr::null_mut()
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            pyo3::panic::PanicException::new_err(format!("{}(): internal error: {what}", params.name))
                .restore(py);
            std::ptr::null_mut()
        }
    }
}

/// The arguments of one call by parameter (positional ones, then keyword-only ones): `None`
/// where the caller gave none.
///
/// # Errors
/// `TypeError` as Python's parser words it: too many positional arguments, a missing required
/// argument, an unexpected keyword, a parameter given twice.
///
/// # Safety
/// As [`method`]'s.
#[allow(unsafe_code)]
unsafe fn parse<'py, const N: usize>(
    py: Python<'py>,
    p: &Params,
    args: *const *mut ffi::PyObject,
    nargs: ffi::Py_ssize_t,
    kwnames: *mut ffi::PyObject,
) -> PyResult<[Option<Bound<'py, PyAny>>; N]> {
    let mut out: [Option<Bound<'py, PyAny>>; N] = std::array::from_fn(|_| None);
    let given = usize::try_from(nargs).unwrap_or(0);
    if given > p.positional.len() {
        return Err(PyTypeError::new_err(format!(
            "{}() takes at most {} positional arguments ({given} given)",
            p.name,
            p.positional.len()
        )));
    }
    for (k, slot) in out.iter_mut().enumerate().take(given) {
        // SAFETY: `args` holds `nargs` live references.
        *slot = Some(unsafe { Bound::from_borrowed_ptr(py, *args.add(k)) });
    }
    if !kwnames.is_null() {
        // SAFETY: `kwnames` is a tuple of str, one per value after the positional ones.
        let count = unsafe { ffi::PyTuple_Size(kwnames) };
        for i in 0..usize::try_from(count).unwrap_or(0) {
            // SAFETY: i < the tuple's size; the item is borrowed from the tuple.
            let key =
                unsafe { Bound::from_borrowed_ptr(py, ffi::PyTuple_GetItem(kwnames, i as ffi::Py_ssize_t)) };
            let k = index_of(p, &key).ok_or_else(|| {
                let key = key.str().map(|s| s.to_string()).unwrap_or_default();
                PyTypeError::new_err(format!("{}() got an unexpected keyword argument '{key}'", p.name))
            })?;
            if out[k].is_some() {
                let name = parameter(p, k).to_string_lossy();
                return Err(PyTypeError::new_err(format!(
                    "{}() got multiple values for argument '{name}'",
                    p.name
                )));
            }
            // SAFETY: the value of keyword i follows the positional arguments.
            out[k] = Some(unsafe { Bound::from_borrowed_ptr(py, *args.add(given + i)) });
        }
    }
    if let Some(k) = (0..p.required).find(|&k| out[k].is_none()) {
        let name = parameter(p, k).to_string_lossy();
        return Err(PyTypeError::new_err(format!("{}() missing required argument '{name}'", p.name)));
    }
    Ok(out)
}

/// Parameter `k`: the positional ones, then the keyword-only ones.
fn parameter(p: &Params, k: usize) -> &'static CStr {
    if k < p.positional.len() {
        p.positional[k]
    } else {
        p.keyword_only[k - p.positional.len()]
    }
}

/// The index of the parameter named `key` (a str): by identity with the interned names first
/// (a keyword written in the caller's code is an interned str), else by comparison with the
/// ASCII names (no decoding either way).
#[allow(unsafe_code)]
fn index_of(p: &Params, key: &Bound<'_, PyAny>) -> Option<usize> {
    let n = p.positional.len() + p.keyword_only.len();
    let interned = p.interned.get_or_init(key.py(), || {
        (0..n).map(|k| PyString::intern(key.py(), &parameter(p, k).to_string_lossy()).unbind()).collect()
    });
    if let Some(k) = interned.iter().position(|name| name.as_ptr() == key.as_ptr()) {
        return Some(k);
    }
    if !key.is_instance_of::<PyString>() {
        return None;
    }
    // SAFETY: `key` is a live str object; the names are NUL-terminated ASCII.
    (0..n).find(|&k| unsafe {
        ffi::PyUnicode_CompareWithASCIIString(key.as_ptr(), parameter(p, k).as_ptr()) == 0
    })
}

/// A required argument parsed by [`parse`] (`parse` has checked that it is there).
pub fn required<'a, 'py>(arg: &'a Option<Bound<'py, PyAny>>, name: &str) -> PyResult<&'a Bound<'py, PyAny>> {
    arg.as_ref().ok_or_else(|| PyValueError::new_err(format!("internal error: {name} is missing")))
}

/// The most entries a strided vector is gathered into on the stack ([`read_vector`]).
pub const GATHER: usize = 64;

/// Room on the stack for one gathered vector, left uninitialised (zeroing three of them was
/// a memset of 1.5 KB per call, a twentieth of a call's cost).
pub struct Gather([std::mem::MaybeUninit<f64>; GATHER]);

impl Gather {
    /// Room for `K` vectors.
    pub fn new<const K: usize>() -> [Gather; K] {
        std::array::from_fn(|_| Gather([std::mem::MaybeUninit::uninit(); GATHER]))
    }
}

/// The entries of `obj` if it is a 1-D numpy array of native float64 (aligned): read in place
/// when contiguous, else gathered from its strides into `buf` (up to [`GATHER`] entries).
/// `None` for anything else (a list, another dtype, a longer strided vector, more dimensions):
/// the general path converts those.
///
/// The array's fields are read as numpy's own macros read them, and the slice is not
/// registered with the `numpy` crate's borrow tracking (two locked hash-map updates per array,
/// a third of a small call's cost). That is sound because the slice lives only within one call
/// that holds the GIL throughout and runs no Python code (abi3 excludes free-threaded builds),
/// so no other thread can write the array meanwhile.
#[allow(unsafe_code)]
pub fn read_vector<'a>(obj: &'a Bound<'_, PyAny>, buf: &'a mut Gather) -> Option<&'a [f64]> {
    let py = obj.py();
    // SAFETY: a type check first; then the fields of a live numpy array, read as numpy's
    // PyArray_NDIM, PyArray_DESCR, PyArray_DIMS, PyArray_STRIDES and PyArray_DATA read them.
    unsafe {
        if npyffi::PyArray_Check(py, obj.as_ptr()) == 0 {
            return None;
        }
        let fields = &*npyffi::_PyArray_GET_ITEM_DATA(obj.as_ptr().cast());
        if fields.nd != 1 || fields.flags & npyffi::NPY_ARRAY_ALIGNED == 0 {
            return None;
        }
        let descr = &*npyffi::_PyDataType_GET_ITEM_DATA(fields.descr);
        let native = matches!(descr.byteorder as u8, b'=' | b'|')
            || (cfg!(target_endian = "little") && descr.byteorder as u8 == b'<');
        if descr.type_num != NPY_TYPES::NPY_DOUBLE as i32 || !native {
            return None;
        }
        let len = usize::try_from(*fields.dimensions).ok()?;
        let stride = *fields.strides;
        let data = fields.data as *const f64;
        if len == 0 {
            return Some(&[]);
        }
        if stride == std::mem::size_of::<f64>() as isize {
            return Some(std::slice::from_raw_parts(data, len));
        }
        if len > GATHER || stride % std::mem::size_of::<f64>() as isize != 0 {
            return None;
        }
        let step = stride / std::mem::size_of::<f64>() as isize;
        for (k, x) in buf.0.iter_mut().take(len).enumerate() {
            x.write(*data.offset(k as isize * step));
        }
        // the first `len` entries were written just above
        Some(std::slice::from_raw_parts(buf.0.as_ptr().cast::<f64>(), len))
    }
}

/// The entries of every argument if each is a float64 numpy vector ([`read_vector`]): one state,
/// read without conversions.
pub fn read_vectors<'a, const K: usize>(
    args: &'a [(&str, &'a Bound<'_, PyAny>); K],
    bufs: &'a mut [Gather; K],
) -> Option<[&'a [f64]; K]> {
    let mut out: [&[f64]; K] = [&[]; K];
    for ((slot, (_, obj)), buf) in out.iter_mut().zip(args.iter()).zip(bufs.iter_mut()) {
        *slot = read_vector(obj, buf)?;
    }
    Some(out)
}
