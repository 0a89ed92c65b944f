// Publishes one MissionWeights sample (as an operator would) for the
// cross-process tests, waits until it is acknowledged, stays a while for
// late joiners, and exits.
#include <chrono>
#include <thread>

#include <CLI/CLI.hpp>

#include "auvmap/dds/convert.hpp"
#include "auvmap/dds/participant.hpp"

int main(int argc, char** argv) {
  CLI::App app{"publish one MissionWeights sample"};
  int domain = 0, readers = 1;
  double linger_s = 0.0;
  unsigned long long revision = 1;
  double alpha_info = 1.0, alpha_coll = 10.0, alpha_zone = 1.0;
  std::vector<double> box;  // north0 north1 east0 east1 of a forbidden zone
  app.add_option("--domain", domain)->required();
  app.add_option("--revision", revision)->required();
  app.add_option("--alpha-info", alpha_info);
  app.add_option("--alpha-coll", alpha_coll);
  app.add_option("--alpha-zone", alpha_zone);
  app.add_option("--forbidden-box", box)->expected(4);
  app.add_option("--readers", readers, "wait until this many readers matched");
  app.add_option("--linger-s", linger_s, "stay this long after, so late joiners get the sample (transient local)");
  CLI11_PARSE(app, argc, argv);
  auvmap::mission::MissionWeights w;
  w.revision = revision;
  w.alpha_info = alpha_info;
  w.alpha_coll = alpha_coll;
  w.alpha_zone = alpha_zone;
  if (box.size() == 4) {
    auvmap::mission::Zone z;
    z.kind = auvmap::mission::Zone::Kind::kForbidden;
    z.polygon = {{box[0], box[2]}, {box[1], box[2]}, {box[1], box[3]}, {box[0], box[3]}};
    w.zones.push_back(z);
  }
  auvmap::dds::Participant p(domain, "auvmap-test-weights", auvmap::dds::TransportProfile::kLocalhost);
  auto writer = p.MakeWriter<::auvmap::MissionWeights>();
  for (int i = 0; i < 100 && writer.matched() < readers; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  writer.Write(auvmap::dds::ToIdl(w));
  const bool acked = writer.WaitForAcks(5.0);
  std::this_thread::sleep_for(std::chrono::duration<double>(linger_s));
  return acked ? 0 : 1;
}
