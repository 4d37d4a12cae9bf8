// Bounds-checked glTF accessor reading (glTF 2.0 §3.6.2 "Accessors", §3.11 "Animations" for the
// normalized-integer dequantization rules, which apply to every normalized accessor).
#include "accessor.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace kiln::scene::detail {

namespace {

// Sparse or view-less accessors are materialized; refuse to allocate more than this for a file.
constexpr std::uint64_t kMaxMaterializedBytes = std::uint64_t(1) << 30;

int matrix_rows(int type) {
  switch (type) {
    case TINYGLTF_TYPE_MAT2: return 2;
    case TINYGLTF_TYPE_MAT3: return 3;
    case TINYGLTF_TYPE_MAT4: return 4;
    default: return 0;
  }
}

// Byte offset of component c inside one element: matrix columns start on 4-byte boundaries.
std::size_t component_offset(int type, int component_type, int c) {
  int size = component_size(component_type);
  int rows = matrix_rows(type);
  if (rows == 0) return std::size_t(c) * size;
  std::size_t column_bytes = (std::size_t(rows) * size + 3) & ~std::size_t(3);
  return std::size_t(c / rows) * column_bytes + std::size_t(c % rows) * size;
}

std::size_t padded_element_size(int type, int component_type) {
  int rows = matrix_rows(type);
  if (rows == 0) return std::size_t(component_count(type)) * component_size(component_type);
  std::size_t column_bytes = (std::size_t(rows) * component_size(component_type) + 3) & ~std::size_t(3);
  return column_bytes * rows;
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Checks that buffer view `index` lies inside its buffer; returns the view.
Result<const tinygltf::BufferView*> checked_view(const tinygltf::Model& model, int index, const std::string& file,
                                                 const std::string& what) {
  if (index < 0 || std::size_t(index) >= model.bufferViews.size()) {
    return bad_input(file, what + " refers to buffer view " + std::to_string(index) + ", which does not exist");
  }
  const auto& view = model.bufferViews[index];
  if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size()) {
    return bad_input(file, "buffer view " + std::to_string(index) + " refers to buffer " + std::to_string(view.buffer) +
                               ", which does not exist");
  }
  const auto& buffer = model.buffers[view.buffer];
  std::uint64_t end = std::uint64_t(view.byteOffset) + std::uint64_t(view.byteLength);
  if (end > buffer.data.size() || end < view.byteOffset) {
    return bad_input(file, "buffer view " + std::to_string(index) + " (bytes " + std::to_string(view.byteOffset) + "–" +
                               std::to_string(end) + ") runs past the end of buffer " + std::to_string(view.buffer) +
                               " (" + std::to_string(buffer.data.size()) + " bytes)");
  }
  return &view;
}

}  // namespace

int component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;  // INT and DOUBLE are not glTF 2.0 accessor component types
  }
}

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

std::string_view type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown type";
  }
}

std::string_view component_type_name(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    default: return "unknown component type";
  }
}

Result<Accessor> Accessor::open(const tinygltf::Model& model, int index, const std::string& file,
                                const std::string& role) {
  std::string what = "accessor " + std::to_string(index) + " (" + role + ")";
  if (index < 0 || std::size_t(index) >= model.accessors.size()) {
    return bad_input(file, role + " refers to accessor " + std::to_string(index) + ", which does not exist");
  }
  const tinygltf::Accessor& acc = model.accessors[index];

  Accessor out;
  out.component_type_ = acc.componentType;
  out.type_ = acc.type;
  out.components_ = component_count(acc.type);
  out.normalized_ = acc.normalized;
  if (component_size(acc.componentType) == 0) {
    return bad_input(file, what + " has an invalid component type " + std::to_string(acc.componentType));
  }
  if (out.components_ == 0) {
    return bad_input(file, what + " has an invalid type " + std::to_string(acc.type));
  }
  if (acc.count > (std::size_t(1) << 32)) {
    return bad_input(file, what + " has an implausible count of " + std::to_string(acc.count));
  }
  out.count_ = acc.count;
  out.element_size_ = padded_element_size(acc.type, acc.componentType);
  std::uint64_t packed_bytes = std::uint64_t(out.count_) * out.element_size_;

  if (acc.bufferView >= 0) {
    auto view = checked_view(model, acc.bufferView, file, what);
    if (!view) return view.error();
    const tinygltf::BufferView& bv = **view;
    if (bv.byteStride > 252 || acc.byteOffset > bv.byteLength) {
      return bad_input(file, what + ": byte offset or stride outside buffer view " + std::to_string(acc.bufferView));
    }
    std::uint64_t stride = bv.byteStride ? bv.byteStride : out.element_size_;
    if (stride < out.element_size_) {
      return bad_input(file, what + ": buffer view " + std::to_string(acc.bufferView) + " has a byte stride of " +
                                 std::to_string(stride) + ", smaller than one element (" +
                                 std::to_string(out.element_size_) + " bytes)");
    }
    if (acc.byteOffset % component_size(acc.componentType) != 0) {
      return bad_input(file, what + " has a byte offset that is not a multiple of its component size");
    }
    if (out.count_ > 0) {
      std::uint64_t needed = std::uint64_t(acc.byteOffset) + stride * (out.count_ - 1) + out.element_size_;
      if (needed > bv.byteLength) {
        return bad_input(file, what + " needs " + std::to_string(needed) + " bytes but buffer view " +
                                   std::to_string(acc.bufferView) + " holds " + std::to_string(bv.byteLength));
      }
    }
    const unsigned char* base = model.buffers[bv.buffer].data.data() + bv.byteOffset + acc.byteOffset;
    out.data_.resize(packed_bytes);
    for (std::size_t i = 0; i < out.count_; ++i) {
      std::memcpy(out.data_.data() + i * out.element_size_, base + i * stride, out.element_size_);
    }
  } else {
    if (packed_bytes > kMaxMaterializedBytes) {
      return bad_input(
          file, what + " has no buffer view and a count of " + std::to_string(out.count_) + ", too large to hold");
    }
    out.data_.assign(packed_bytes, 0);  // glTF: an accessor without a buffer view is all zeros
  }

  if (acc.sparse.isSparse) {
    const auto& sp = acc.sparse;
    if (sp.count <= 0 || std::size_t(sp.count) > out.count_) {
      return bad_input(file, what + " has a sparse count of " + std::to_string(sp.count) + " for " +
                                 std::to_string(out.count_) + " elements");
    }
    int index_size = component_size(sp.indices.componentType);
    bool index_type_ok = sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                         sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                         sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    if (!index_type_ok) return bad_input(file, what + " has sparse indices that are not unsigned integers");
    auto iview = checked_view(model, sp.indices.bufferView, file, what + " sparse indices");
    if (!iview) return iview.error();
    auto vview = checked_view(model, sp.values.bufferView, file, what + " sparse values");
    if (!vview) return vview.error();
    if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) {
      return bad_input(file, what + " has a negative sparse byte offset");
    }
    std::uint64_t n = std::uint64_t(sp.count);
    if (std::uint64_t(sp.indices.byteOffset) + n * index_size > (**iview).byteLength) {
      return bad_input(
          file, what + ": sparse indices run past the end of buffer view " + std::to_string(sp.indices.bufferView));
    }
    if (std::uint64_t(sp.values.byteOffset) + n * out.element_size_ > (**vview).byteLength) {
      return bad_input(
          file, what + ": sparse values run past the end of buffer view " + std::to_string(sp.values.bufferView));
    }
    const unsigned char* ip =
        model.buffers[(**iview).buffer].data.data() + (**iview).byteOffset + sp.indices.byteOffset;
    const unsigned char* vp = model.buffers[(**vview).buffer].data.data() + (**vview).byteOffset + sp.values.byteOffset;
    for (std::uint64_t k = 0; k < n; ++k) {
      std::uint64_t target = index_size == 1   ? ip[k]
                             : index_size == 2 ? load<std::uint16_t>(ip + 2 * k)
                                               : load<std::uint32_t>(ip + 4 * k);
      if (target >= out.count_) {
        return bad_input(file, what + " has sparse index " + std::to_string(target) + " out of range (count " +
                                   std::to_string(out.count_) + ")");
      }
      std::memcpy(out.data_.data() + target * out.element_size_, vp + k * out.element_size_, out.element_size_);
    }
  }
  return out;
}

float Accessor::get_float(std::size_t i, int c) const {
  const unsigned char* p = element(i) + component_offset(type_, component_type_, c);
  switch (component_type_) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      auto v = load<std::int8_t>(p);
      return normalized_ ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      auto v = load<std::uint8_t>(p);
      return normalized_ ? float(v) / 255.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      auto v = load<std::int16_t>(p);
      return normalized_ ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      auto v = load<std::uint16_t>(p);
      return normalized_ ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      auto v = load<std::uint32_t>(p);
      return normalized_ ? float(double(v) / 4294967295.0) : float(v);
    }
  }
  return 0.0f;
}

std::uint32_t Accessor::get_uint(std::size_t i) const {
  const unsigned char* p = element(i);
  switch (component_type_) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return load<std::uint8_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<std::uint16_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<std::uint32_t>(p);
    default: return std::numeric_limits<std::uint32_t>::max();
  }
}

}  // namespace kiln::scene::detail
