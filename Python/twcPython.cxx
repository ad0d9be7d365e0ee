// SPDX-License-Identifier: BSD-3-Clause
// _twccore: the VTK-free codec (twc::encode, twc::decode, twc::inspect) for
// numpy, without VTK objects. Conversion only: the arguments come checked and
// shaped by twc/numpy_api.py, and every rule about the data is the core's
// (Sequence::validate, CellArray::validate), so its sentences reach Python
// as twc.Error.
#include "twcCodec.h"
#include "twcDecoder.h"
#include "twcInfo.h"
#include "twcLifting.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

namespace py = pybind11;

namespace
{

/// A numpy array that takes over a vector's storage (no copy of the frames).
template <class T>
py::array_t<T> toArray(std::vector<T>&& values, std::vector<py::ssize_t> shape)
{
  auto* owner = new std::vector<T>(std::move(values));
  py::capsule free(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owner->data(), free);
}

template <class T>
std::vector<T> toVector(const py::array_t<T, py::array::c_style | py::array::forcecast>& a)
{
  return std::vector<T>(a.data(), a.data() + a.size());
}

/// The bytes of any object with the buffer protocol (bytes, bytearray,
/// memoryview, a numpy uint8 array), without a copy.
struct Bytes
{
  py::buffer_info info;
  const std::uint8_t* data() const { return static_cast<const std::uint8_t*>(info.ptr); }
  std::size_t size() const { return static_cast<std::size_t>(info.size * info.itemsize); }
};

Bytes bytesOf(const py::buffer& b)
{
  Bytes r{ b.request() };
  if (r.info.ndim > 1 && !(r.info.strides.empty()))
  {
    // Multi-dimensional buffers are taken only when contiguous (numpy's c_style).
    py::ssize_t expect = r.info.itemsize;
    for (py::ssize_t d = r.info.ndim; d-- > 0;)
    {
      if (r.info.strides[d] != expect)
        throw py::value_error("The data must be a contiguous buffer of bytes.");
      expect *= r.info.shape[d];
    }
  }
  return r;
}

/// One data array as numpy_api passes it: (name, association 0 point / 1
/// cell, VTK type id, components, time-varying, raw bytes).
using ArrayTuple = std::tuple<std::string, int, int, int, bool, py::bytes>;

py::bytes encode(py::array points, const py::array_t<double, py::array::c_style | py::array::forcecast>& times,
  const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& types,
  const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& offsets,
  const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& connectivity,
  bool unstructured, const std::vector<ArrayTuple>& arrays, const std::string& control,
  double target, const std::string& wavelet, int levels, bool autoLevels, bool renumber,
  std::size_t segment, const std::vector<std::pair<std::string, std::string>>& fields)
{
  twc::Sequence seq;
  seq.kind = unstructured ? twc::DatasetKind::UnstructuredGrid : twc::DatasetKind::PolyData;
  if (points.ndim() != 3)
    throw py::value_error("The positions must be an array of shape (T, V, 3).");
  seq.numFrames = static_cast<std::size_t>(points.shape(0));
  seq.numPoints = static_cast<std::size_t>(points.shape(1));
  if (py::isinstance<py::array_t<float>>(points))
  {
    seq.scalar = twc::ScalarKind::Float32;
    seq.points32 = toVector<float>(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(points));
  }
  else
  {
    seq.scalar = twc::ScalarKind::Float64;
    seq.points64 = toVector<double>(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points));
  }
  seq.times = toVector<double>(times);
  seq.cells.types = toVector<std::uint8_t>(types);
  seq.cells.offsets = toVector<std::int64_t>(offsets);
  seq.cells.connectivity = toVector<std::int64_t>(connectivity);
  for (const auto& [name, association, vtkType, components, timeVarying, values] : arrays)
  {
    twc::DataArray a;
    a.name = name;
    a.association = association ? twc::DataArray::Association::Cell : twc::DataArray::Association::Point;
    a.vtkType = vtkType;
    a.components = components;
    a.timeVarying = timeVarying;
    const std::string_view raw = values;
    a.values.assign(raw.begin(), raw.end());
    seq.arrays.push_back(std::move(a));
  }

  twc::EncoderOptions opt; // the defaults of `twc encode`
  if (control == "step")
  {
    opt.control = twc::RateControl::Step;
    opt.step = target;
  }
  else if (control == "kg_error")
  {
    opt.control = twc::RateControl::KGError;
    opt.kgError = target;
  }
  else if (control == "max_error")
  {
    opt.control = twc::RateControl::MaxError;
    opt.maxError = target;
  }
  else
  {
    opt.rate = target;
  }
  opt.scheme = twc::parseWaveletScheme(wavelet);
  opt.levels = levels;
  opt.autoLevels = autoLevels;
  opt.renumberPoints = renumber;
  opt.segmentFrames = segment;
  for (const auto& [name, bound] : fields)
  {
    // "*": every array not named.
    if (name == "*")
      opt.otherFields = twc::FieldBound::parse(bound);
    else
      opt.fieldBounds.emplace_back(name, twc::FieldBound::parse(bound));
  }

  twc::EncodeResult r;
  {
    py::gil_scoped_release release;
    r = twc::encode(seq, opt);
  }
  return py::bytes(reinterpret_cast<const char*>(r.bytes.data()), r.bytes.size());
}

py::dict decode(const py::buffer& data, int level, std::int64_t first, std::int64_t last)
{
  const Bytes b = bytesOf(data);
  twc::DecoderOptions opt;
  opt.detailLevels = level;
  twc::DecodeResult d;
  {
    // Only the time segments that hold frames [first, last) are decoded.
    py::gil_scoped_release release;
    const twc::FileDecoder file(b.data(), b.size());
    const std::size_t T = file.header().numFrames;
    const std::size_t f0 = first < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(first), T);
    const std::size_t f1 = last < 0 ? T : std::min<std::size_t>(static_cast<std::size_t>(last), T);
    if (f0 >= f1)
    {
      d.sequence.kind = file.header().kind;
      d.sequence.scalar = file.header().scalar;
      d.sequence.numPoints = file.header().numPoints;
      d.sequence.cells = file.cells();
      d.renumbered = file.renumbered();
      for (const twc::DataArray& a : file.staticArrays())
        d.sequence.arrays.push_back(a);
      for (twc::DataArray a : file.timeVaryingArrays())
        d.sequence.arrays.push_back(a);
    }
    else
    {
      d = file.decodeFrames(f0, f1, opt);
    }
  }
  twc::Sequence& s = d.sequence;
  const std::vector<py::ssize_t> shape{ static_cast<py::ssize_t>(s.numFrames),
    static_cast<py::ssize_t>(s.numPoints), 3 };
  py::dict r;
  r["unstructured"] = s.kind == twc::DatasetKind::UnstructuredGrid;
  r["positions"] = s.scalar == twc::ScalarKind::Float32 ? py::object(toArray(std::move(s.points32), shape))
                                                         : py::object(toArray(std::move(s.points64), shape));
  const auto n = [](const auto& v) { return std::vector<py::ssize_t>{ static_cast<py::ssize_t>(v.size()) }; };
  r["times"] = toArray(std::vector<double>(s.times), n(s.times));
  r["types"] = toArray(std::vector<std::uint8_t>(s.cells.types), n(s.cells.types));
  r["offsets"] = toArray(std::vector<std::int64_t>(s.cells.offsets), n(s.cells.offsets));
  r["connectivity"] =
    toArray(std::vector<std::int64_t>(s.cells.connectivity), n(s.cells.connectivity));
  std::vector<std::int64_t> frames(d.originalFrames.begin(), d.originalFrames.end());
  r["original_frames"] = toArray(std::move(frames), n(d.originalFrames));
  r["renumbered"] = d.renumbered;
  py::list arrays;
  for (const twc::DataArray& a : s.arrays)
  {
    arrays.append(py::make_tuple(a.name, a.association == twc::DataArray::Association::Cell ? 1 : 0,
      a.vtkType, a.components, a.timeVarying,
      py::bytes(reinterpret_cast<const char*>(a.values.data()), a.values.size())));
  }
  r["arrays"] = arrays;
  py::list coding;
  for (const twc::DataArray& a : s.arrays)
    coding.append(py::make_tuple(a.name, a.association == twc::DataArray::Association::Cell ? 1 : 0,
      a.coding.lossy, a.coding.bound, a.coding.maxError));
  r["coding"] = coding;
  return r;
}

std::string infoJson(const py::buffer& data)
{
  const Bytes b = bytesOf(data);
  py::gil_scoped_release release;
  return twc::infoJson(twc::inspect(b.data(), b.size()));
}

} // namespace

PYBIND11_MODULE(_twccore, m)
{
  m.doc() = "The VTK-free TWC codec for numpy (use twc.compress, twc.decompress, twc.info).";
  // twc::Error carries a sentence for the user; a ValueError, since what the
  // core refuses is the data or the options it was given.
  py::register_exception<twc::Error>(m, "Error", PyExc_ValueError);
  m.def("encode", &encode, py::arg("points"), py::arg("times"), py::arg("types"), py::arg("offsets"),
    py::arg("connectivity"), py::arg("unstructured"), py::arg("arrays"), py::arg("control"),
    py::arg("target"), py::arg("wavelet"), py::arg("levels"), py::arg("auto_levels"),
    py::arg("renumber"), py::arg("segment"), py::arg("fields"));
  m.def("decode", &decode, py::arg("data"), py::arg("level") = -1, py::arg("first") = -1,
    py::arg("last") = -1);
  m.def("info_json", &infoJson, py::arg("data"));
}
