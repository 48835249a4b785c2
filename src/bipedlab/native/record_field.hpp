// Reading a field of one of Python's public records (bipedlab's dataclasses and NamedTuples) in a binding, by
// the C++ field's name: the one conversion every binding of this extension uses.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace bipedlab {

// record.<key> as a T; a record without the field is a KeyError naming the record kind ``what`` and the field.
template <class T>
T record_field(const pybind11::handle& record, const char* key, const char* what) {
  if (!pybind11::hasattr(record, key)) throw pybind11::key_error(std::string(what) + " record lacks " + key);
  return record.attr(key).template cast<T>();
}

}  // namespace bipedlab
