//! `_core.PlanParams` and the choice classes (`Algorithm`, `GuideMethod`, `TransitionKind`, `CostKind`): the
//! core's declarations (`crate::planning::params`, `crate::choice`) as Python classes. No field and no member is
//! named here: both come from the core's lists, so the binding cannot drift from them.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use pyo3::basic::CompareOp;
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple, PyType};

use crate::{join_doc, Algorithm, CostKind, GuideMethod, ParamValue, PlanParams, TransitionKind};

/// The Python name of a member: its file name in capitals, `-` as `_` (`rrt-path` → `RRT_PATH`).
fn member_name(value: &str) -> String {
    value.to_ascii_uppercase().replace('-', "_")
}

/// Declares the Python class of each choice enum and `choice_object`, which turns a choice type's name and a
/// member's name into the Python member.
macro_rules! py_choices {
    ($( $py:ident($core:ty, $pyname:literal) { $($extra:tt)* } )+) => {
        $(
            #[doc = concat!("The Python face of `", stringify!($core), "`: one instance per member, as class attributes.")]
            #[pyclass(name = $pyname, module = "dualcarry._core", frozen)]
            #[derive(Clone, Copy)]
            pub struct $py(pub $core);

            #[pymethods]
            impl $py {
                /// A member from its name (`"rrt-path"`, `"RRT_PATH"`, any case) or a member.
                #[new]
                fn new(value: &Bound<'_, PyAny>) -> PyResult<Self> {
                    if let Ok(member) = value.cast::<$py>() {
                        return Ok(*member.get());
                    }
                    match value.cast::<PyString>() {
                        Ok(text) => Ok($py(<$core>::parse(&text.to_cow()?)?)),
                        Err(_) => Err(PyTypeError::new_err(format!(
                            "{} must be a name ({}), not {}",
                            <$core>::WHAT,
                            <$core>::names().join(", "),
                            value.get_type().name()?
                        ))),
                    }
                }

                /// The name in files and on the command line (`"rrt-path"`).
                #[getter]
                fn value(&self) -> &'static str {
                    self.0.name()
                }

                /// The attribute name (`"RRT_PATH"`).
                #[getter]
                fn name(&self) -> String {
                    member_name(self.0.name())
                }

                /// What the member does.
                #[getter]
                fn description(&self) -> String {
                    join_doc(self.0.doc())
                }

                /// Every member, in declaration order.
                #[classmethod]
                fn members(_cls: &Bound<'_, PyType>) -> Vec<$py> {
                    <$core>::ALL.iter().map(|v| $py(*v)).collect()
                }

                fn __str__(&self) -> &'static str {
                    self.0.name()
                }

                fn __repr__(&self) -> String {
                    format!("{}.{}", $pyname, member_name(self.0.name()))
                }

                /// Equal to the same member and to its name (as a `StrEnum` member is), so `r.algorithm == "rrt"`.
                fn __richcmp__(&self, other: &Bound<'_, PyAny>, op: CompareOp) -> PyResult<Py<PyAny>> {
                    let py = other.py();
                    let same = if let Ok(member) = other.cast::<$py>() {
                        member.get().0 == self.0
                    } else if let Ok(text) = other.cast::<PyString>() {
                        text.to_cow()? == self.0.name()
                    } else {
                        return Ok(py.NotImplemented());
                    };
                    Ok(match op {
                        CompareOp::Eq => PyBool::new(py, same).to_owned().into_any().unbind(),
                        CompareOp::Ne => PyBool::new(py, !same).to_owned().into_any().unbind(),
                        _ => py.NotImplemented(),
                    })
                }

                /// The hash of the name, so a member and its name are one key.
                fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
                    PyString::new(py, self.0.name()).hash()
                }

                fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyType>, (&'static str,))> {
                    Ok((slf.get_type(), (slf.get().0.name(),)))
                }

                $($extra)*
            }
        )+

        /// The Python member for a choice type's name (`Field::type_name`) and a member's name.
        fn choice_object<'py>(py: Python<'py>, type_name: &str, value: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
            $(
                if type_name == <$core>::TYPE_NAME {
                    return Ok(Some(Bound::new(py, $py(<$core>::parse(value)?))?.into_any()));
                }
            )+
            Ok(None)
        }

        /// Adds the classes and their members to the module.
        fn register_choices(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $(
                m.add_class::<$py>()?;
                let class = m.py().get_type::<$py>();
                for v in <$core>::ALL {
                    class.setattr(member_name(v.name()).as_str(), Bound::new(m.py(), $py(*v))?)?;
                }
            )+
            Ok(())
        }

        /// A choice member given from Python, as its name.
        fn choice_text(value: &Bound<'_, PyAny>) -> Option<&'static str> {
            $(
                if let Ok(member) = value.cast::<$py>() {
                    return Some(member.get().0.name());
                }
            )+
            None
        }
    };
}

py_choices! {
    PyAlgorithm(Algorithm, "Algorithm") {
        /// Does this planner follow a guiding path (rrt-path, trrt-path)?
        #[getter]
        fn guided(&self) -> bool {
            self.0.guided()
        }
        /// Does this planner run the transition test (trrt, trrt-path)?
        #[getter]
        fn uses_transition_test(&self) -> bool {
            self.0.uses_transition_test()
        }
    }
    PyGuideMethod(GuideMethod, "GuideMethod") {}
    PyTransitionKind(TransitionKind, "TransitionKind") {}
    PyCostKind(CostKind, "CostKind") {}
}

/// A Python object as a parameter value (the core checks its type against the field's).
pub(crate) fn param_value(value: &Bound<'_, PyAny>) -> PyResult<ParamValue> {
    if value.is_none() {
        return Ok(ParamValue::Null);
    }
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(ParamValue::Bool(b.is_true()));
    }
    if value.is_instance_of::<PyInt>() {
        // Beyond 128 bits is beyond every range; saturate so the message names a range error.
        let saturated = if value.lt(0)? { i128::MIN } else { i128::MAX };
        return Ok(ParamValue::Int(value.extract::<i128>().unwrap_or(saturated)));
    }
    if let Ok(f) = value.cast::<PyFloat>() {
        return Ok(ParamValue::Float(f.value()));
    }
    if let Ok(text) = value.cast::<PyString>() {
        return Ok(ParamValue::Text(text.to_cow()?.into_owned()));
    }
    if let Some(name) = choice_text(value) {
        return Ok(ParamValue::Text(name.to_string()));
    }
    let class = value.get_type();
    let (module, name) = (class.module()?.to_cow()?.into_owned(), class.name()?.to_cow()?.into_owned());
    // numpy scalars: np.bool_ is a bool, integer types have __index__, floating types __float__.
    if module == "numpy" {
        if name == "bool" || name == "bool_" {
            return Ok(ParamValue::Bool(value.is_truthy()?));
        }
        if value.hasattr("__index__")? {
            if let Ok(i) = value.call_method0("__index__")?.extract::<i128>() {
                return Ok(ParamValue::Int(i));
            }
        }
        if let Ok(f) = value.extract::<f64>() {
            return Ok(ParamValue::Float(f));
        }
    }
    Ok(ParamValue::Other(name))
}

/// A parameter value as a plain Python object (a choice as its name).
pub(crate) fn plain_object<'py>(py: Python<'py>, value: &ParamValue) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        ParamValue::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        ParamValue::Int(i) => i.into_pyobject(py)?.into_any(),
        ParamValue::Float(x) => PyFloat::new(py, *x).into_any(),
        ParamValue::Text(s) => PyString::new(py, s).into_any(),
        ParamValue::Null | ParamValue::Other(_) => py.None().into_bound(py),
    })
}

/// Field `name`'s value as Python sees it: a choice as its class's member.
fn field_object<'py>(py: Python<'py>, name: &str, value: &ParamValue) -> PyResult<Bound<'py, PyAny>> {
    if let ParamValue::Text(text) = value {
        if let Some(field) = PlanParams::fields().into_iter().find(|f| f.name == name) {
            if let Some(member) = choice_object(py, field.type_name, text)? {
                return Ok(member);
            }
        }
    }
    plain_object(py, value)
}

/// The planner parameters (`crate::planning::PlanParams`): keyword-only, immutable, every value checked by the
/// core when set.
#[pyclass(name = "PlanParams", module = "dualcarry._core", frozen)]
#[derive(Clone)]
pub struct PyPlanParams {
    pub inner: PlanParams,
}

impl PyPlanParams {
    /// `base` with `changes` applied (`None`: no change).
    fn apply(mut base: PlanParams, changes: Option<&Bound<'_, PyDict>>) -> PyResult<PyPlanParams> {
        if let Some(changes) = changes {
            for (key, value) in changes.iter() {
                let key = key.cast::<PyString>().map_err(|_| PyTypeError::new_err("parameter names must be str"))?;
                base.set(&key.to_cow()?, &param_value(&value)?)?;
            }
        }
        Ok(PyPlanParams { inner: base })
    }

    /// The defaults a set of fields starts from: the documented defaults of the named algorithm, or of the default
    /// algorithm when none is named (`PlanParams::for_algorithm` either way, so `PlanParams()` is
    /// `PlanParams.for_algorithm("trrt-path")`, as `dualcarry plan` without `-a` plans).
    fn base(fields: Option<&Bound<'_, PyDict>>) -> PyResult<PlanParams> {
        let mut base = PlanParams::default();
        if let Some(algorithm) = fields.map(|f| f.get_item("algorithm")).transpose()?.flatten() {
            base.set("algorithm", &param_value(&algorithm)?)?;
        }
        Ok(PlanParams::for_algorithm(base.algorithm))
    }

    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, value) in self.inner.values() {
            d.set_item(name, plain_object(py, &value)?)?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PyPlanParams {
    /// `PlanParams(*, algorithm=..., step=..., ...)`: the documented defaults of `algorithm` (default
    /// trrt-path) with the given fields changed. An unknown name or a value of the wrong type raises TypeError,
    /// a value out of range ValueError; each message names the field (and the range).
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::apply(Self::base(fields)?, fields)
    }

    /// The documented defaults of `algorithm` (an `Algorithm` or its name).
    #[staticmethod]
    fn for_algorithm(algorithm: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut p = PlanParams::default();
        p.set("algorithm", &param_value(algorithm)?)?;
        Ok(PyPlanParams { inner: PlanParams::for_algorithm(p.algorithm) })
    }

    /// A copy with `changes` applied (only those fields change, `algorithm` included).
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::apply(self.inner.clone(), changes)
    }

    /// Every field as plain JSON values (choices as their names), in declaration order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.as_dict(py)
    }

    /// The inverse of `to_dict`: the algorithm's defaults (trrt-path without one) with the given fields set;
    /// the same checks as the constructor.
    #[staticmethod]
    fn from_dict(data: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::apply(Self::base(Some(data))?, Some(data))
    }

    /// Sets field `name` from a command-line word (`"0.2"`, `"none"`, `"rrt-path"`), on a copy.
    fn with_text(&self, name: &str, text: &str) -> PyResult<Self> {
        let mut p = self.inner.clone();
        p.set_text(name, text)?;
        Ok(PyPlanParams { inner: p })
    }

    /// The field names, in declaration order.
    #[staticmethod]
    fn field_names() -> Vec<&'static str> {
        PlanParams::NAMES.to_vec()
    }

    /// Every field as a dict: name, type, default, allowed (values in words), choices, doc.
    #[staticmethod]
    fn describe(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
        let out = PyList::empty(py);
        for f in PlanParams::fields() {
            let d = PyDict::new(py);
            d.set_item("name", f.name)?;
            d.set_item("type", f.type_name)?;
            d.set_item("default", plain_object(py, &f.default)?)?;
            d.set_item("allowed", f.allowed)?;
            d.set_item("choices", PyTuple::new(py, f.choices)?)?;
            d.set_item("doc", f.doc)?;
            out.append(d)?;
        }
        Ok(out)
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.inner.get(name) {
            Ok(value) => field_object(py, name, &value),
            Err(_) => Err(PyAttributeError::new_err(format!("'PlanParams' object has no attribute {name:?}"))),
        }
    }

    fn __setattr__(&self, name: &str, _value: &Bound<'_, PyAny>) -> PyResult<()> {
        Err(PyAttributeError::new_err(format!(
            "PlanParams is immutable: use params.replace({name}=...) for a changed copy"
        )))
    }

    fn __delattr__(&self, name: &str) -> PyResult<()> {
        Err(PyAttributeError::new_err(format!("PlanParams is immutable: cannot delete {name:?}")))
    }

    fn __dir__(slf: &Bound<'_, Self>) -> PyResult<Vec<String>> {
        let mut names: Vec<String> = slf.get_type().dir()?.extract()?;
        names.extend(PlanParams::NAMES.iter().map(|s| s.to_string()));
        names.sort();
        Ok(names)
    }

    fn __richcmp__(&self, other: &Bound<'_, PyAny>, op: CompareOp) -> Py<PyAny> {
        let py = other.py();
        let Ok(other) = other.cast::<PyPlanParams>() else {
            return py.NotImplemented();
        };
        let same = self.inner == other.get().inner;
        match op {
            CompareOp::Eq => PyBool::new(py, same).to_owned().into_any().unbind(),
            CompareOp::Ne => PyBool::new(py, !same).to_owned().into_any().unbind(),
            _ => py.NotImplemented(),
        }
    }

    fn __hash__(&self) -> isize {
        let mut h = DefaultHasher::new();
        for (name, value) in self.inner.values() {
            name.hash(&mut h);
            match value {
                // + 0.0 makes -0.0 hash as 0.0, which it equals.
                ParamValue::Float(x) => (x + 0.0).to_bits().hash(&mut h),
                other => other.to_string().hash(&mut h),
            }
        }
        h.finish() as isize
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let mut parts = Vec::new();
        for (name, value) in self.inner.values() {
            parts.push(format!("{name}={}", plain_object(py, &value)?.repr()?));
        }
        Ok(format!("PlanParams({})", parts.join(", ")))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        Ok((slf.get_type().getattr("from_dict")?, (slf.get().as_dict(slf.py())?,)))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register_choices(m)?;
    m.add_class::<PyPlanParams>()?;
    Ok(())
}
