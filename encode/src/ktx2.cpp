// KTX2 textures (ktx2.h): the container of the KTX 2.0 specification, with the basic data format
// descriptor of the Khronos Data Format specification for each of the two formats.
#include "kiln/encode/ktx2.h"

#include <Imath/half.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

namespace kiln::encode {

namespace {

constexpr std::array<std::uint8_t, 12> kIdentifier = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kHeaderBytes = 12 + 9 * 4 + 4 * 4 + 2 * 8;  // identifier, header, index
constexpr std::size_t kLevelIndexBytes = 3 * 8;

std::size_t texel_bytes(Ktx2Format f) { return f == Ktx2Format::rgba16f ? 8 : 4; }

void put32(std::vector<std::uint8_t>& out, std::size_t at, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out[at + b] = std::uint8_t(v >> (8 * b));
}
void put64(std::vector<std::uint8_t>& out, std::size_t at, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) out[at + b] = std::uint8_t(v >> (8 * b));
}
std::uint32_t get32(std::span<const std::uint8_t> in, std::size_t at) {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= std::uint32_t(in[at + b]) << (8 * b);
  return v;
}
std::uint64_t get64(std::span<const std::uint8_t> in, std::size_t at) {
  return std::uint64_t(get32(in, at)) | std::uint64_t(get32(in, at + 4)) << 32;
}

std::size_t align(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

// One sample of a basic descriptor block: bit offset, bit length − 1, channel id | qualifiers, lower, upper.
struct Sample {
  std::uint32_t offset, length, channel, lower, upper;
};

std::vector<std::uint32_t> descriptor(Ktx2Format f) {
  constexpr std::uint32_t kFloat = 0x80, kSigned = 0x40, kExponent = 0x20;
  constexpr std::uint32_t kMinusOne = 0xBF800000u, kOne = 0x3F800000u;  // -1.0f and 1.0f as bits
  std::vector<Sample> samples;
  if (f == Ktx2Format::rgba16f) {
    const std::uint32_t channels[4] = {0, 1, 2, 15};  // R, G, B, A
    for (std::uint32_t c = 0; c < 4; ++c)
      samples.push_back({16 * c, 15, channels[c] | kFloat | kSigned, kMinusOne, kOne});
  } else {
    for (std::uint32_t c = 0; c < 3; ++c) {
      samples.push_back({9 * c, 8, c, 0, 8448});          // the 9-bit mantissa
      samples.push_back({27, 4, c | kExponent, 15, 31});  // the shared 5-bit exponent, bias 15
    }
  }
  const std::uint32_t block = 24 + 16 * std::uint32_t(samples.size());
  std::vector<std::uint32_t> words = {4 + block, 0, 2u | block << 16,
                                      1u | 1u << 8 | 1u << 16,  // RGBSDA, BT.709 primaries, linear, straight alpha
                                      0, std::uint32_t(texel_bytes(f)), 0};
  for (const Sample& s : samples)
    words.insert(words.end(), {s.offset | s.length << 16 | s.channel << 24, 0, s.lower, s.upper});
  return words;
}

// Key/value entries, each padded to 4 bytes, keys in byte order.
std::vector<std::uint8_t> key_values(const std::string& writer) {
  std::vector<std::uint8_t> out;
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"KTXorientation", "rd"}, {"KTXwriter", writer}}) {
    const std::string entry = key + '\0' + value + '\0';
    const std::size_t at = out.size();
    out.resize(align(at + 4 + entry.size(), 4), 0);
    put32(out, at, std::uint32_t(entry.size()));
    std::memcpy(out.data() + at + 4, entry.data(), entry.size());
  }
  return out;
}

void write_texels(const RgbImage& level, Ktx2Format f, std::uint8_t* out) {
  for (std::size_t i = 0; i < level.texels.size(); ++i) {
    const glm::vec3 c = level.texels[i];
    if (f == Ktx2Format::rgba16f) {
      const Imath::half h[4] = {Imath::half(c.r), Imath::half(c.g), Imath::half(c.b), Imath::half(1.0f)};
      for (int k = 0; k < 4; ++k) {
        const std::uint16_t bits = h[k].bits();
        out[8 * i + 2 * k] = std::uint8_t(bits);
        out[8 * i + 2 * k + 1] = std::uint8_t(bits >> 8);
      }
    } else {
      const std::uint32_t v = pack_e5b9g9r9(c);
      for (int b = 0; b < 4; ++b) out[4 * i + b] = std::uint8_t(v >> (8 * b));
    }
  }
}

glm::vec3 read_texel(std::span<const std::uint8_t> in, std::size_t at, Ktx2Format f) {
  if (f == Ktx2Format::e5b9g9r9) return unpack_e5b9g9r9(get32(in, at));
  glm::vec3 c;
  for (int k = 0; k < 3; ++k) {
    Imath::half h;
    h.setBits(std::uint16_t(in[at + 2 * k] | in[at + 2 * k + 1] << 8));
    c[k] = float(h);
  }
  return c;
}

}  // namespace

RgbImage next_mip_level(const RgbImage& image, std::span<const std::uint8_t> holds,
                        std::vector<std::uint8_t>& holds_below) {
  RgbImage out;
  out.width = std::max(1, image.width / 2);
  out.height = std::max(1, image.height / 2);
  out.texels.assign(std::size_t(out.width) * out.height, glm::vec3(0.0f));
  holds_below.assign(out.texels.size(), 0);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      glm::vec3 sum(0.0f);
      int n = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int sx = std::min(2 * x + dx, image.width - 1), sy = std::min(2 * y + dy, image.height - 1);
          const std::size_t i = std::size_t(sy) * image.width + sx;
          if (!holds.empty() && !holds[i]) continue;
          sum += image.texels[i];
          ++n;
        }
      const std::size_t o = std::size_t(y) * out.width + x;
      if (n > 0) out.texels[o] = sum / float(n);
      holds_below[o] = n > 0;
    }
  return out;
}

std::vector<std::uint8_t> ktx2_bytes(std::span<const RgbImage> levels, Ktx2Format format, const std::string& writer) {
  const std::vector<std::uint32_t> dfd = descriptor(format);
  const std::vector<std::uint8_t> kvd = key_values(writer);
  const std::size_t dfd_at = kHeaderBytes + kLevelIndexBytes * levels.size(), kvd_at = dfd_at + 4 * dfd.size();
  std::size_t end = kvd_at + kvd.size();
  // Level data from the smallest level to the base, each aligned to lcm(texel size, 4).
  std::vector<std::size_t> at(levels.size());
  for (std::size_t l = levels.size(); l-- > 0;) {
    at[l] = align(end, texel_bytes(format));
    end = at[l] + levels[l].texels.size() * texel_bytes(format);
  }
  std::vector<std::uint8_t> out(end, 0);
  std::memcpy(out.data(), kIdentifier.data(), kIdentifier.size());
  const std::uint32_t header[9] = {std::uint32_t(format), format == Ktx2Format::rgba16f ? 2u : 4u,
                                   std::uint32_t(levels[0].width), std::uint32_t(levels[0].height), 0, 0, 1,
                                   std::uint32_t(levels.size()), 0};
  for (int k = 0; k < 9; ++k) put32(out, 12 + 4 * k, header[k]);
  put32(out, 48, std::uint32_t(dfd_at));
  put32(out, 52, std::uint32_t(4 * dfd.size()));
  put32(out, 56, std::uint32_t(kvd_at));
  put32(out, 60, std::uint32_t(kvd.size()));  // 64, 72: no supercompression global data
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const std::uint64_t bytes = levels[l].texels.size() * texel_bytes(format);
    put64(out, kHeaderBytes + kLevelIndexBytes * l, at[l]);
    put64(out, kHeaderBytes + kLevelIndexBytes * l + 8, bytes);
    put64(out, kHeaderBytes + kLevelIndexBytes * l + 16, bytes);
    write_texels(levels[l], format, out.data() + at[l]);
  }
  for (std::size_t k = 0; k < dfd.size(); ++k) put32(out, dfd_at + 4 * k, dfd[k]);
  std::memcpy(out.data() + kvd_at, kvd.data(), kvd.size());
  return out;
}

Result<Ktx2File> read_ktx2(std::span<const std::uint8_t> in) {
  auto bad = [](const std::string& why) { return Error{ErrorCode::bad_input, why}; };
  if (in.size() < kHeaderBytes || !std::equal(kIdentifier.begin(), kIdentifier.end(), in.begin()))
    return bad("not a KTX2 file");
  Ktx2File file;
  const std::uint32_t format = get32(in, 12), width = get32(in, 20), height = get32(in, 24);
  if (format != std::uint32_t(Ktx2Format::rgba16f) && format != std::uint32_t(Ktx2Format::e5b9g9r9))
    return bad("VkFormat " + std::to_string(format) + " is neither R16G16B16A16_SFLOAT nor E5B9G9R9_UFLOAT_PACK32");
  file.format = Ktx2Format(format);
  if (get32(in, 28) != 0 || get32(in, 32) > 1 || get32(in, 36) != 1) return bad("not a single 2-D image");
  if (get32(in, 44) != 0) return bad("supercompressed");
  const std::uint32_t levels = std::max(1u, get32(in, 40));
  if (width == 0 || height == 0 || width > 65536 || height > 65536 || levels > 17) return bad("bad image size");
  if (in.size() < kHeaderBytes + kLevelIndexBytes * levels) return bad("the level index lies outside the file");
  for (std::uint32_t l = 0; l < levels; ++l) {
    RgbImage level;
    level.width = int(std::max(1u, width >> l));
    level.height = int(std::max(1u, height >> l));
    const std::size_t index = kHeaderBytes + kLevelIndexBytes * l;
    const std::uint64_t at = get64(in, index), bytes = get64(in, index + 8);
    const std::uint64_t need = std::uint64_t(level.width) * level.height * texel_bytes(file.format);
    if (bytes != need || at > in.size() || in.size() - at < bytes)
      return bad("level " + std::to_string(l) + " lies outside the file or has the wrong size");
    level.texels.resize(std::size_t(level.width) * level.height);
    for (std::size_t i = 0; i < level.texels.size(); ++i)
      level.texels[i] = read_texel(in, std::size_t(at) + i * texel_bytes(file.format), file.format);
    file.levels.push_back(std::move(level));
  }
  return file;
}

std::uint32_t pack_e5b9g9r9(const glm::vec3& rgb) {
  constexpr int kBits = 9, kBias = 15, kMaxExp = 31;
  const float top = float((1 << kBits) - 1) / float(1 << kBits) * std::ldexp(1.0f, kMaxExp - kBias);
  glm::vec3 c;
  for (int k = 0; k < 3; ++k) c[k] = std::isfinite(rgb[k]) ? std::clamp(rgb[k], 0.0f, top) : 0.0f;
  const float m = std::max({c.r, c.g, c.b});
  int e = std::max(-kBias - 1, int(std::floor(std::log2(std::max(m, 1e-30f))))) + 1 + kBias;
  if (std::floor(m / std::ldexp(1.0f, e - kBias - kBits) + 0.5f) == float(1 << kBits)) ++e;
  const float step = std::ldexp(1.0f, e - kBias - kBits);
  std::uint32_t v = std::uint32_t(e) << 27;
  for (int k = 0; k < 3; ++k) v |= std::min(511u, std::uint32_t(std::floor(c[k] / step + 0.5f))) << (9 * k);
  return v;
}

glm::vec3 unpack_e5b9g9r9(std::uint32_t v) {
  const float step = std::ldexp(1.0f, int(v >> 27) - 15 - 9);
  return glm::vec3(float(v & 511u), float(v >> 9 & 511u), float(v >> 18 & 511u)) * step;
}

}  // namespace kiln::encode
