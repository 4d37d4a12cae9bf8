// Private to kiln::scene: bounds-checked reading of glTF accessors (glTF 2.0 §3.6 and §3.11).
//
// An accessor is opened once: every offset, stride and sparse index is checked against the buffers, and
// its elements are copied into one packed array (sparse substitution applied), so reading element i can
// never run outside a buffer however broken the file is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "kiln/core/result.h"

namespace kiln::scene::detail {

int component_size(int component_type);  // bytes; 0 for an unknown type
int component_count(int type);           // 1 (SCALAR) … 16 (MAT4); 0 for an unknown type
std::string_view type_name(int type);    // "SCALAR", "VEC3", …
std::string_view component_type_name(int component_type);

class Accessor {
 public:
  // `file` and `role` ("POSITION of mesh 2, primitive 0") are used in error messages.
  static Result<Accessor> open(const tinygltf::Model& model, int index, const std::string& file,
                               const std::string& role);

  std::size_t count() const { return count_; }
  int components() const { return components_; }
  int component_type() const { return component_type_; }
  int type() const { return type_; }
  bool normalized() const { return normalized_; }
  std::size_t element_size() const { return element_size_; }  // bytes, with matrix column padding

  // Component c of element i as a float, dequantized as the glTF spec says for normalized integers.
  float get_float(std::size_t i, int c) const;
  // Element i of an unsigned integer scalar accessor (indices).
  std::uint32_t get_uint(std::size_t i) const;
  // The packed bytes of element i.
  const unsigned char* element(std::size_t i) const { return data_.data() + i * element_size_; }

 private:
  std::vector<unsigned char> data_;
  std::size_t count_ = 0;
  std::size_t element_size_ = 0;
  int components_ = 0;
  int component_type_ = 0;
  int type_ = 0;
  bool normalized_ = false;
};

}  // namespace kiln::scene::detail
