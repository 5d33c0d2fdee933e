#include "npy.h"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>

#include "regard/core/files.h"

namespace regard::tracking::internal {

namespace {

// The value of `key` in the header's Python dict literal: the text after "'key':" up to the next
// ',' or '}' outside brackets, trimmed.
std::string_view DictValue(std::string_view header, std::string_view key) {
  std::string quoted(1, '\'');
  quoted.append(key).push_back('\'');
  std::size_t at = header.find(quoted);
  if (at == std::string_view::npos) return {};
  at = header.find(':', at + quoted.size());
  if (at == std::string_view::npos) return {};
  std::size_t end = at + 1;
  int depth = 0;
  for (; end < header.size(); ++end) {
    const char c = header[end];
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if (depth == 0 && (c == ',' || c == '}')) break;
    if (depth < 0) break;
  }
  std::string_view v = header.substr(at + 1, end - at - 1);
  while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
  while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
  return v;
}

std::uint32_t LittleEndian(std::string_view bytes, std::size_t at, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  return v;
}

}  // namespace

Result<std::vector<double>> ParseNpy(std::string_view bytes, std::string_view name) {
  const std::string where(name);
  if (bytes.size() < 10 || bytes.substr(0, 6) != "\x93NUMPY")
    return ParseError(where + ": not a NumPy .npy file (expected the magic \\x93NUMPY)");
  const int major = static_cast<unsigned char>(bytes[6]);
  if (major < 1 || major > 3)
    return ParseError(where + ": .npy version " + std::to_string(major) + " (expected 1, 2 or 3)");
  const std::size_t len_bytes = major == 1 ? 2 : 4, header_at = 8 + len_bytes;
  if (bytes.size() < header_at) return ParseError(where + ": the .npy header is cut off");
  const std::uint64_t header_len = LittleEndian(bytes, 8, len_bytes);
  if (header_len > bytes.size() - header_at)
    return ParseError(where + ": the .npy header declares " + std::to_string(header_len) +
                      " bytes, the file has " + std::to_string(bytes.size() - header_at) + " after it");
  const std::string_view header = bytes.substr(header_at, header_len);
  const std::string_view descr = DictValue(header, "descr");
  std::size_t item = 0;
  if (descr == "'<f8'")
    item = 8;
  else if (descr == "'<f4'")
    item = 4;
  else
    return ParseError(where + ": 'descr' is " + Excerpt(descr.empty() ? "missing" : descr) +
                      " (expected '<f8' or '<f4': little-endian floats)");
  if (DictValue(header, "fortran_order") != "False")
    return ParseError(where + ": 'fortran_order' must be False");
  std::string_view shape = DictValue(header, "shape");
  if (shape.size() < 3 || shape.front() != '(' || shape.back() != ')')
    return ParseError(where + ": 'shape' is " + Excerpt(shape.empty() ? "missing" : shape) +
                      " (expected (n,))");
  shape = shape.substr(1, shape.size() - 2);
  if (!shape.empty() && shape.back() == ',') shape.remove_suffix(1);
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(shape.data(), shape.data() + shape.size(), n);
  if (ec != std::errc() || end != shape.data() + shape.size())
    return ParseError(where + ": 'shape' is (" + Excerpt(shape) + ") (expected one dimension, (n,))");
  const std::string_view data = bytes.substr(header_at + header_len);
  if (n > data.size() / item || n * item != data.size())
    return ParseError(where + ": the shape says " + std::to_string(n) + " values of " + std::to_string(item) +
                      " bytes, the file holds " + std::to_string(data.size()) + " bytes of data");
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (item == 8) {
      std::memcpy(&out[i], data.data() + 8 * i, 8);
    } else {
      float f;
      std::memcpy(&f, data.data() + 4 * i, 4);
      out[i] = f;
    }
  }
  return out;
}

}  // namespace regard::tracking::internal
