// Listens on the MissionWeights topic (as any agent would) and prints each
// sample it takes as one JSON line: revision, weights and zones. Exits when
// a sample of at least --until-revision came (status 0) or after
// --seconds (status 1).
#include <chrono>
#include <cstdio>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "auvmap/dds/convert.hpp"
#include "auvmap/dds/participant.hpp"

int main(int argc, char** argv) {
  CLI::App app{"print the MissionWeights samples of a domain"};
  int domain = 0;
  double seconds = 60.0;
  unsigned long long until = 1;
  app.add_option("--domain", domain)->required();
  app.add_option("--seconds", seconds, "longest wait");
  app.add_option("--until-revision", until, "stop after a sample of this revision or later");
  CLI11_PARSE(app, argc, argv);
  auvmap::dds::Participant p(domain, "auvmap-test-weights-listener", auvmap::dds::TransportProfile::kLocalhost);
  auto reader = p.MakeReader<::auvmap::MissionWeights>();
  std::vector<::auvmap::MissionWeights> got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    reader.Wait(0.1);
    got.clear();
    reader.TakeAll(got);
    for (const auto& w : got) {
      nlohmann::json zones = nlohmann::json::array();
      for (const auto& z : w.zones()) {
        nlohmann::json poly = nlohmann::json::array();
        for (const auto& v : z.polygon()) poly.push_back({v.north_m(), v.east_m()});
        zones.push_back({{"kind", z.kind() == ::auvmap::ZoneKind::FORBIDDEN ? "forbidden" : "high_interest"},
                         {"weight", z.weight()},
                         {"polygon", poly}});
      }
      const nlohmann::json line = {{"revision", w.revision()},   {"alpha_info", w.alpha_info()},
                                   {"alpha_coll", w.alpha_coll()}, {"alpha_zone", w.alpha_zone()},
                                   {"zones", zones}};
      std::printf("%s\n", line.dump().c_str());
      std::fflush(stdout);
      if (w.revision() >= until) return 0;
    }
  }
  return 1;
}
