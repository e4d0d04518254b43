// `roomcat categorize ROOM` with every digit (bridge_e2e_test.py): the room
// loaded and streamed exactly as the CLI does (client/model_commands.cc:
// sim::LoadRoom, sensor::ToProto, the category cleared, StreamSession), its
// final answer printed as JSON, where the CLI prints two decimals.
//   categorize_reference HOST:PORT ROOM_DIR

#include <iostream>
#include <sstream>

#include "client/roomcat_client.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"

namespace {

std::string Json(const roomcat::v1::CategoryDistribution& d) {
  std::ostringstream out;
  out.precision(17);
  out << "{\"map_category\": \"" << d.map_category() << "\", \"available\": "
      << (d.available() ? "true" : "false") << ", \"probabilities\": {";
  for (int i = 0; i < d.probabilities_size(); ++i) {
    out << (i ? ", " : "") << "\"" << d.probabilities(i).category()
        << "\": " << d.probabilities(i).probability();
  }
  out << "}}";
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: categorize_reference HOST:PORT ROOM_DIR\n";
    return 2;
  }
  roomcat::client::ClientOptions options;
  options.address = argv[1];
  options.long_call_deadline_s = 0;  // as the CLI without --deadline
  auto client = roomcat::client::RoomcatClient::Connect(options);
  if (!client.ok()) {
    std::cerr << client.status().ToString() << "\n";
    return 1;
  }
  auto room = roomcat::sim::LoadRoom(argv[2]);
  if (!room.ok()) {
    std::cerr << room.status().ToString() << "\n";
    return 1;
  }
  roomcat::v1::RecordedSession recorded = roomcat::sensor::ToProto(room->session);
  recorded.mutable_start()->clear_category();
  auto answer = (*client)->StreamSession(recorded);
  if (!answer.ok()) {
    std::cerr << answer.status().ToString() << "\n";
    return 1;
  }
  std::cout.precision(17);
  std::cout << "{\"scans\": " << recorded.scans_size() << ", \"odometry\": "
            << recorded.odometry_size() << ", \"images_sent\": " << recorded.images_size()
            << ", \"dictionary_version\": \"" << answer->dictionary_version()
            << "\", \"lmvgs\": " << answer->lmvgs() << ", \"images\": " << answer->images()
            << ", \"laser\": " << Json(answer->laser()) << ", \"vision\": "
            << Json(answer->vision()) << ", \"fused\": " << Json(answer->fused()) << "}\n";
  return 0;
}
