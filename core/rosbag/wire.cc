#include "core/rosbag/wire.h"

#include <bit>

namespace roomcat::rosbag {

static_assert(std::endian::native == std::endian::little,
              "the wire codec copies little-endian primitives as they are");

namespace {
constexpr size_t kCdrHeaderBytes = 4;
}  // namespace

Result<WireReader> WireReader::Open(std::string_view bytes, Dialect dialect) {
  if (dialect == Dialect::kRos1) return WireReader(bytes, dialect, 0, false);
  if (bytes.size() < kCdrHeaderBytes) {
    return InvalidArgumentError("CDR message of " + std::to_string(bytes.size()) +
                                " bytes has no 4-byte encapsulation header");
  }
  const auto kind = static_cast<uint8_t>(bytes[1]);
  if (bytes[0] != 0 || kind > 1) {
    return InvalidArgumentError(
        "CDR encapsulation 0x" + std::to_string(static_cast<uint8_t>(bytes[0])) + "/" +
        std::to_string(kind) + " is not plain CDR (only CDR_BE = 0 and CDR_LE = 1 are read)");
  }
  return WireReader(bytes, dialect, kCdrHeaderBytes, kind == 0);
}

Status WireReader::Need(size_t n, const char* what) const {
  if (n > remaining()) {
    return InvalidArgumentError("truncated message: " + std::string(what) + " of " +
                                std::to_string(n) + " bytes at byte " + std::to_string(pos_) +
                                ", the message has " + std::to_string(bytes_.size()));
  }
  return Status::Ok();
}

Status WireReader::Align(size_t n) {
  if (dialect_ == Dialect::kRos1) return Status::Ok();
  const size_t a = std::min<size_t>(n, 8);
  const size_t rel = pos_ - origin_;
  const size_t pad = (a - rel % a) % a;
  RC_RETURN_IF_ERROR(Need(pad, "padding"));
  pos_ += pad;
  return Status::Ok();
}

Status WireReader::SequenceLength(uint32_t* n, size_t element_size) {
  const size_t at = pos_;
  RC_RETURN_IF_ERROR(U32(n));
  if (element_size > 0 && static_cast<uint64_t>(*n) * element_size > remaining() + 8) {
    return InvalidArgumentError("truncated message: a sequence of " + std::to_string(*n) +
                                " elements at byte " + std::to_string(at) + " needs " +
                                std::to_string(static_cast<uint64_t>(*n) * element_size) +
                                " bytes, " + std::to_string(remaining()) + " left");
  }
  return Status::Ok();
}

Status WireReader::String(std::string* v) {
  uint32_t n = 0;
  RC_RETURN_IF_ERROR(SequenceLength(&n, 1));
  RC_RETURN_IF_ERROR(Need(n, "a string"));
  size_t len = n;
  // CDR counts the NUL terminator; ROS 1 has none.
  if (dialect_ == Dialect::kCdr && len > 0 && bytes_[pos_ + len - 1] == '\0') --len;
  v->assign(bytes_.data() + pos_, len);
  pos_ += n;
  return Status::Ok();
}

Status WireReader::F32Sequence(std::vector<float>* v) {
  uint32_t n = 0;
  RC_RETURN_IF_ERROR(SequenceLength(&n, sizeof(float)));
  v->resize(n);
  if (n == 0) return Status::Ok();
  RC_RETURN_IF_ERROR(Align(sizeof(float)));
  RC_RETURN_IF_ERROR(Need(size_t{n} * sizeof(float), "a float sequence"));
  if (!big_endian_) {
    std::memcpy(v->data(), bytes_.data() + pos_, size_t{n} * sizeof(float));
    pos_ += size_t{n} * sizeof(float);
    return Status::Ok();
  }
  for (auto& x : *v) RC_RETURN_IF_ERROR(F32(&x));
  return Status::Ok();
}

Status WireReader::F64Array(double* v, size_t n) {
  for (size_t i = 0; i < n; ++i) RC_RETURN_IF_ERROR(F64(&v[i]));
  return Status::Ok();
}

Status WireReader::Bytes(std::string* v) {
  uint32_t n = 0;
  RC_RETURN_IF_ERROR(SequenceLength(&n, 1));
  RC_RETURN_IF_ERROR(Need(n, "a byte sequence"));
  v->assign(bytes_.data() + pos_, n);
  pos_ += n;
  return Status::Ok();
}

WireWriter::WireWriter(Dialect dialect) : dialect_(dialect), origin_(0) {
  if (dialect == Dialect::kCdr) {
    out_.assign("\x00\x01\x00\x00", kCdrHeaderBytes);
    origin_ = kCdrHeaderBytes;
  }
}

void WireWriter::Align(size_t n) {
  if (dialect_ == Dialect::kRos1) return;
  const size_t a = std::min<size_t>(n, 8);
  const size_t rel = out_.size() - origin_;
  out_.append((a - rel % a) % a, '\0');
}

void WireWriter::String(std::string_view v) {
  const bool nul = dialect_ == Dialect::kCdr;
  U32(static_cast<uint32_t>(v.size() + (nul ? 1 : 0)));
  out_.append(v);
  if (nul) out_.push_back('\0');
}

void WireWriter::F32Sequence(const std::vector<float>& v) {
  U32(static_cast<uint32_t>(v.size()));
  for (float x : v) F32(x);
}

void WireWriter::F64Array(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i) F64(v[i]);
}

void WireWriter::Bytes(std::string_view v) {
  U32(static_cast<uint32_t>(v.size()));
  out_.append(v);
}

}  // namespace roomcat::rosbag
