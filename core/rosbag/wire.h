#ifndef ROOMCAT_CORE_ROSBAG_WIRE_H_
#define ROOMCAT_CORE_ROSBAG_WIRE_H_

// The two ways ROS serializes a message, behind one reader and one writer:
//  - ROS 1: little endian, no padding, strings as uint32 length + bytes;
//  - ROS 2 (CDR, the rosbag2 default): a 4-byte encapsulation header (byte 1
//    = 0 big endian, 1 little endian), then each primitive aligned to its own
//    size (at most 8) relative to the payload start, i.e. the first byte
//    after the header; strings as uint32 length including a NUL terminator.
// Errors name the byte offset in the message where the read went wrong.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"

namespace roomcat::rosbag {

enum class Dialect { kRos1, kCdr };

class WireReader {
 public:
  // For kCdr, reads and checks the encapsulation header (CDR_BE / CDR_LE
  // only; XCDR2 and parameter lists are refused by name).
  static Result<WireReader> Open(std::string_view bytes, Dialect dialect);

  Status U8(uint8_t* v) { return Primitive(v); }
  Status U32(uint32_t* v) { return Primitive(v); }
  Status I32(int32_t* v) { return Primitive(v); }
  Status F32(float* v) { return Primitive(v); }
  Status F64(double* v) { return Primitive(v); }
  Status String(std::string* v);
  // A sequence length (uint32), checked against the bytes left for
  // `element_size`-byte elements.
  Status SequenceLength(uint32_t* n, size_t element_size);
  Status F32Sequence(std::vector<float>* v);
  Status F64Array(double* v, size_t n);
  Status Bytes(std::string* v);  // uint8[] / sequence<uint8>

  size_t offset() const { return pos_; }  // from the start of the message
  size_t remaining() const { return bytes_.size() - pos_; }
  Dialect dialect() const { return dialect_; }

 private:
  WireReader(std::string_view bytes, Dialect dialect, size_t origin, bool big_endian)
      : bytes_(bytes), dialect_(dialect), origin_(origin), pos_(origin), big_endian_(big_endian) {}
  Status Align(size_t n);
  Status Need(size_t n, const char* what) const;
  template <typename T>
  Status Primitive(T* v) {
    RC_RETURN_IF_ERROR(Align(sizeof(T)));
    RC_RETURN_IF_ERROR(Need(sizeof(T), "a field"));
    unsigned char b[sizeof(T)];
    std::memcpy(b, bytes_.data() + pos_, sizeof(T));
    if (big_endian_) {
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    std::memcpy(v, b, sizeof(T));
    pos_ += sizeof(T);
    return Status::Ok();
  }

  std::string_view bytes_;
  Dialect dialect_;
  size_t origin_;  // where alignment counts from (after the CDR header)
  size_t pos_;
  bool big_endian_;
};

// Writes little endian (CDR_LE for kCdr).
class WireWriter {
 public:
  explicit WireWriter(Dialect dialect);

  void U8(uint8_t v) { Primitive(v); }
  void U32(uint32_t v) { Primitive(v); }
  void I32(int32_t v) { Primitive(v); }
  void F32(float v) { Primitive(v); }
  void F64(double v) { Primitive(v); }
  void String(std::string_view v);
  void F32Sequence(const std::vector<float>& v);
  void F64Array(const double* v, size_t n);
  void Bytes(std::string_view v);

  const std::string& bytes() const { return out_; }
  std::string Take() { return std::move(out_); }

 private:
  void Align(size_t n);
  template <typename T>
  void Primitive(T v) {
    Align(sizeof(T));
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }

  Dialect dialect_;
  size_t origin_;
  std::string out_;
};

}  // namespace roomcat::rosbag

#endif  // ROOMCAT_CORE_ROSBAG_WIRE_H_
