//! Python face of `crate::flightlog`: a `FlightLogScanner` that collects pose columns over the chunks of a log.
//!
//! Chunk data arrives as Python `bytes`, which are immutable, so the scan borrows them instead of copying;
//! the work runs with the interpreter released.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyDict, PyList};

use super::convert::rows_to_py;
use crate::{crc32, ChannelKind, RawMessage, Scanner};

#[pyclass(name = "FlightLogScanner", module = "dualcarry._core")]
struct PyScanner {
    inner: Scanner,
}

fn raw_list<'py>(py: Python<'py>, raw: Vec<RawMessage>) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for m in raw {
        list.append((m.channel_id, m.log_time, PyBytes::new(py, &m.data)))?;
    }
    Ok(list)
}

#[pymethods]
impl PyScanner {
    #[new]
    fn new() -> Self {
        PyScanner { inner: Scanner::new() }
    }

    /// Registers a channel: kind 0 ignore (count only), 1 ROS 2 Odometry, 2 ROS 2 PoseStamped, 3 ROS 1
    /// Odometry, 4 ROS 1 PoseStamped, 5 raw (messages handed back by `scan`).
    fn set_channel(&mut self, channel_id: u32, kind: u8) -> PyResult<()> {
        let kind = ChannelKind::from_code(kind)?;
        self.inner.set_channel(channel_id, kind);
        Ok(())
    }

    fn knows(&self, channel_id: u32) -> bool {
        self.inner.knows(channel_id)
    }

    /// Scans the records of one decompressed chunk. Returns `(unknown_meta, messages, consumed, damage, raw)`:
    /// `unknown_meta` lists `(opcode, offset, length)` of the Schema and Channel records when the chunk defines
    /// a channel not registered yet (then nothing was taken: register them and scan again); `raw` lists
    /// `(channel_id, log_time, bytes)` of the raw channels' messages.
    #[allow(clippy::type_complexity)]
    fn scan<'py>(
        &mut self,
        py: Python<'py>,
        data: &[u8],
    ) -> PyResult<(Vec<(u8, usize, usize)>, u64, usize, Option<String>, Bound<'py, PyList>)> {
        let inner = &mut self.inner;
        let report = py.detach(|| inner.scan(data));
        let raw = raw_list(py, report.raw)?;
        Ok((report.unknown_meta, report.messages, report.consumed, report.damage, raw))
    }

    /// Scans the records of one decompressed ROS 1 bag chunk; returns as `scan` does, `unknown_meta` listing the
    /// chunk's connection records `(0x07, offset, length)` when one defines a connection not registered yet.
    #[allow(clippy::type_complexity)]
    fn scan_ros1<'py>(
        &mut self,
        py: Python<'py>,
        data: &[u8],
    ) -> PyResult<(Vec<(u8, usize, usize)>, u64, usize, Option<String>, Bound<'py, PyList>)> {
        let inner = &mut self.inner;
        let report = py.detach(|| inner.scan_ros1(data));
        let raw = raw_list(py, report.raw)?;
        Ok((report.unknown_meta, report.messages, report.consumed, report.damage, raw))
    }

    /// A batch of messages: `channels[i]`, `log_times[i]`, `payloads[i]` (bytes), e.g. rows of a rosbag2 SQLite
    /// file; returns the raw channels' messages as `(channel_id, log_time, bytes)`.
    fn add_batch<'py>(
        &mut self,
        py: Python<'py>,
        channels: Vec<u32>,
        log_times: Vec<u64>,
        payloads: Vec<PyBackedBytes>,
    ) -> PyResult<Bound<'py, PyList>> {
        if channels.len() != log_times.len() || channels.len() != payloads.len() {
            return Err(pyo3::exceptions::PyValueError::new_err("channels, log_times and payloads differ in length"));
        }
        let inner = &mut self.inner;
        let raw = py.detach(|| {
            let slices: Vec<&[u8]> = payloads.iter().map(|p| p.as_ref()).collect();
            inner.add_batch(&channels, &log_times, &slices)
        });
        raw_list(py, raw)
    }

    /// One message found outside a chunk; returns it back as `(channel_id, log_time, bytes)` for raw channels.
    fn add_message<'py>(
        &mut self,
        py: Python<'py>,
        channel_id: u32,
        log_time: u64,
        data: &[u8],
    ) -> PyResult<Option<(u32, u64, Bound<'py, PyBytes>)>> {
        Ok(self
            .inner
            .add_message(channel_id, log_time, data)
            .map(|m| (m.channel_id, m.log_time, PyBytes::new(py, &m.data))))
    }

    /// Messages seen per channel id.
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.inner.counts {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Takes a pose channel's columns: `(log_time u64 (N,), stamp_ns i64 (N,), xyz f64 (N, 3), bad, first_error,
    /// first_raw)`: `first_raw` is the payload of the first message decoded, for a check against a reference decoder.
    #[allow(clippy::type_complexity)]
    fn take<'py>(
        &mut self,
        py: Python<'py>,
        channel_id: u32,
    ) -> PyResult<(
        Bound<'py, PyArray1<u64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray2<f64>>,
        u64,
        Option<String>,
        Option<Bound<'py, PyBytes>>,
    )> {
        let cols = self.inner.take(channel_id);
        let xyz = rows_to_py(py, &cols.xyz)?;
        let first = cols.first_raw.as_deref().map(|b| PyBytes::new(py, b));
        Ok((
            PyArray1::from_vec(py, cols.log_time),
            PyArray1::from_vec(py, cols.stamp_ns),
            xyz,
            cols.bad,
            cols.first_error,
            first,
        ))
    }
}

/// CRC-32 of `data` as MCAP computes it (chunk `uncompressed_crc`).
#[pyfunction]
fn mcap_crc32(py: Python<'_>, data: &[u8]) -> u32 {
    py.detach(|| crc32(data))
}

/// Stamp and position of one serialized pose message: `(stamp_ns, x, y, z)`; kind as in `set_channel`.
#[pyfunction]
fn decode_pose(kind: u8, data: &[u8]) -> PyResult<(i64, f64, f64, f64)> {
    let p = crate::decode_pose(ChannelKind::from_code(kind)?, data)?;
    Ok((p.stamp_ns, p.position[0], p.position[1], p.position[2]))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScanner>()?;
    m.add_function(wrap_pyfunction!(mcap_crc32, m)?)?;
    m.add_function(wrap_pyfunction!(decode_pose, m)?)?;
    Ok(())
}
