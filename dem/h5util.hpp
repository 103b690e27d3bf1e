#pragma once
// Small HDF5 helpers for checkpoints: 1-D datasets and scalar attributes.

#include <H5Cpp.h>

#include <cstdint>
#include <string>
#include <vector>

namespace granrheo::dem::h5 {

template <class T> inline H5::PredType Type();
template <> inline H5::PredType Type<double>() { return H5::PredType::NATIVE_DOUBLE; }
template <> inline H5::PredType Type<std::int32_t>() { return H5::PredType::NATIVE_INT32; }
template <> inline H5::PredType Type<std::int8_t>() { return H5::PredType::NATIVE_INT8; }
template <> inline H5::PredType Type<std::int64_t>() { return H5::PredType::NATIVE_INT64; }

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
  H5::DataSpace space = ds.getSpace();
  hsize_t dims[1] = {0};
  space.getSimpleExtentDims(dims);
  std::vector<T> v(dims[0]);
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
  a.read(Type<T>(), &value);
  return value;
}

inline void WriteString(H5::Group& g, const std::string& name, const std::string& s) {
  H5::StrType type(H5::PredType::C_S1, s.empty() ? 1 : s.size());
  H5::Attribute a = g.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, s);
}

inline std::string ReadString(const H5::Group& g, const std::string& name) {
  H5::Attribute a = g.openAttribute(name);
  std::string s;
  a.read(a.getStrType(), s);
  return s;
}

}  // namespace granrheo::dem::h5
