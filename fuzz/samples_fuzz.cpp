// The validators of received samples on arbitrary wire bytes: the first
// byte picks the topic's type, the rest is its CDR payload (with the
// encapsulation header). Decoding fails or the converters and checks
// accept or reject with a reason; never a crash.
#include <cstdint>
#include <cstring>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "auvmap/common/knowledge.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmapPubSubTypes.h"

namespace {

template <typename PubSub, typename T, typename Use>
void Decode(const std::uint8_t* data, std::size_t size, Use use) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  T sample;
  bool ok = false;
  try {
    ok = type.deserialize(&payload, &sample);
  } catch (...) {  // Fast CDR reports a short buffer by throwing
    ok = false;
  }
  if (ok) use(sample);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 7;
  ++data;
  --size;
  using namespace auvmap;
  switch (which) {
    case 0:
      Decode<MeasurementPubSubType, Measurement>(data, size, [](const Measurement& m) {
        (void)CheckMeasurement(dds::FromIdl(m));
      });
      break;
    case 1:
      Decode<MeasurementBatchPubSubType, MeasurementBatch>(data, size, [](const MeasurementBatch& b) {
        const auto parsed = dds::FromIdl(b);
        if (parsed.value)
          for (const auto& m : *parsed.value) (void)CheckMeasurement(m);
      });
      break;
    case 2:
      Decode<DigestPubSubType, Digest>(data, size, [](const Digest& d) { (void)dds::FromIdl(d); });
      break;
    case 3:
      Decode<RepairRequestPubSubType, RepairRequest>(data, size, [](const RepairRequest& r) { (void)dds::FromIdl(r); });
      break;
    case 4:
      Decode<PlannedPathPubSubType, PlannedPath>(data, size, [](const PlannedPath& p) { (void)dds::FromIdl(p); });
      break;
    case 5:
      Decode<MissionWeightsPubSubType, MissionWeights>(data, size, [](const MissionWeights& w) {
        const auto parsed = dds::FromIdl(w);
        if (parsed.value) (void)mission::CheckWeights(*parsed.value);
      });
      break;
    default:
      Decode<CommsLinksPubSubType, CommsLinks>(data, size, [](const CommsLinks& l) { (void)dds::FromIdl(l); });
      break;
  }
  return 0;
}
