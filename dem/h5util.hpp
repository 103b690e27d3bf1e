#pragma once
// Small HDF5 helpers for checkpoints: 1-D datasets and scalar attributes.

#include <H5Cpp.h>

#include <cstdint>
#include <stdexcept>
#include <utility>
#include <string>
#include <vector>

namespace granrheo::dem::h5 {

template <class T> inline H5::PredType Type();
template <> inline H5::PredType Type<double>() { return H5::PredType::NATIVE_DOUBLE; }
template <> inline H5::PredType Type<std::int32_t>() { return H5::PredType::NATIVE_INT32; }
template <> inline H5::PredType Type<std::int8_t>() { return H5::PredType::NATIVE_INT8; }
template <> inline H5::PredType Type<std::int64_t>() { return H5::PredType::NATIVE_INT64; }

// Bytes of the file holding `ds` (0 when unknown): no dataset can claim more
// values than that.
inline hsize_t FileSizeOf(const H5::DataSet& ds) {
  hsize_t size = 0;
  const hid_t file = H5Iget_file_id(ds.getId());
  if (file >= 0) {
    H5Fget_filesize(file, &size);
    H5Fclose(file);
  }
  return size;
}

// Checks on what a file claims before anything is read or allocated from it
// (a corrupt or foreign file): they throw std::runtime_error naming `name`.
//
// The length of the 1-D dataset `ds`. Another rank would make
// getSimpleExtentDims write past a one-element array and the read overrun
// a buffer sized from dims[0]; a length whose values cannot fit in the file
// (our writers never compress and always write the values) would allocate
// whatever a flipped byte says.
inline hsize_t Length1D(const H5::DataSet& ds, const std::string& name, std::size_t element_size) {
  const H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank != 1) throw std::runtime_error("'" + name + "' has rank " + std::to_string(rank) + ", not 1");
  hsize_t dims[1] = {0};
  space.getSimpleExtentDims(dims);
  const hsize_t file_size = FileSizeOf(ds);
  if (dims[0] > file_size / element_size)
    throw std::runtime_error("'" + name + "' claims " + std::to_string(dims[0]) + " values, more than the file holds");
  return dims[0];
}

// The extents of the 2-D dataset `ds`, checked as in Length1D.
inline std::pair<hsize_t, hsize_t> Extent2D(const H5::DataSet& ds, const std::string& name,
                                            std::size_t element_size) {
  const H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank != 2) throw std::runtime_error("'" + name + "' has rank " + std::to_string(rank) + ", not 2");
  hsize_t dims[2] = {0, 0};
  space.getSimpleExtentDims(dims);
  const hsize_t file_size = FileSizeOf(ds);
  if (dims[1] != 0 && dims[0] > file_size / element_size / dims[1])
    throw std::runtime_error("'" + name + "' claims " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                             " values, more than the file holds");
  return {dims[0], dims[1]};
}

// An attribute read into one value must hold exactly one (H5Aread writes
// every element it has).
inline void CheckOneValue(const H5::Attribute& a, const std::string& name) {
  if (a.getSpace().getSimpleExtentNpoints() != 1) throw std::runtime_error("attribute '" + name + "' is not one value");
}

template <class T>
void WriteVector(H5::Group& g, const std::string& name, const std::vector<T>& v) {
  hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  H5::DataSpace space(1, dims);
  H5::DataSet ds = g.createDataSet(name, Type<T>(), space);
  if (!v.empty()) ds.write(v.data(), Type<T>());
}

template <class T>
std::vector<T> ReadVector(const H5::Group& g, const std::string& name) {
  H5::DataSet ds = g.openDataSet(name);
  std::vector<T> v(Length1D(ds, name, sizeof(T)));
  if (!v.empty()) ds.read(v.data(), Type<T>());
  return v;
}

template <class T>
void WriteScalar(H5::Group& g, const std::string& name, T value) {
  H5::Attribute a = g.createAttribute(name, Type<T>(), H5::DataSpace(H5S_SCALAR));
  a.write(Type<T>(), &value);
}

template <class T>
T ReadScalar(const H5::Group& g, const std::string& name) {
  T value{};
  H5::Attribute a = g.openAttribute(name);
  CheckOneValue(a, name);
  a.read(Type<T>(), &value);
  return value;
}

inline void WriteString(H5::H5Object& g, const std::string& name, const std::string& s) {  // a group or a dataset
  H5::StrType type(H5::PredType::C_S1, s.empty() ? 1 : s.size());
  H5::Attribute a = g.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, s);
}

inline std::string ReadString(const H5::Group& g, const std::string& name) {
  H5::Attribute a = g.openAttribute(name);
  CheckOneValue(a, name);
  std::string s;
  a.read(a.getStrType(), s);
  return s;
}

}  // namespace granrheo::dem::h5
