#ifndef ROOMCAT_PROTO_DETERMINISTIC_H_
#define ROOMCAT_PROTO_DETERMINISTIC_H_

// One message → the same bytes every time (map entries sorted): what the
// dictionary store hashes and what `roomcat train` writes, so a file trained
// here and imported there has the content hash the store computes.

#include <string>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/message_lite.h>

namespace roomcat::proto {

inline std::string SerializeDeterministic(const google::protobuf::MessageLite& m) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    m.SerializeToCodedStream(&coded);
  }  // the coded stream flushes into `out` here
  return out;
}

}  // namespace roomcat::proto

#endif  // ROOMCAT_PROTO_DETERMINISTIC_H_
