#include "stream/stage_chain.h"

#include <set>

namespace doppel::stream {

std::optional<ChainGap> find_gap(const std::vector<StageContract>& chain, bool camera_given) {
  std::set<PacketField> written;
  for (size_t i = 0; i < chain.size(); ++i) {
    const StageContract& c = chain[i];
    for (PacketField f : c.reads)
      if (!written.count(f)) return ChainGap{i, f};
    if (c.needs_camera && !camera_given) return ChainGap{i, std::nullopt};
    written.insert(c.writes.begin(), c.writes.end());
  }
  return std::nullopt;
}

std::string describe(const ChainGap& gap, const std::string& name) {
  if (!gap.field)
    return "the " + name + " stage needs the source camera, which the run does not give";
  return "the " + name + " stage reads " + packet_field_description(*gap.field) +
         ", which no stage before it writes";
}

}  // namespace doppel::stream
