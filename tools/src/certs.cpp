#include "certs.hpp"

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/http_options.hpp"
#include "auvmap/common/partitions.hpp"
#include "auvmap/common/security_files.hpp"
#include "auvmap/common/signing.hpp"
#include "auvmap/common/withdrawals.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include <httplib.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"
#include "fleet.hpp"

namespace auvmap::tools {
namespace {

const char* const kIdentitiesFile = "identities.txt";

// The topics of participant.hpp's table, by name.
const char* const kFleetWide[] = {"auvmap/clock", "auvmap/truth", "auvmap/links"};
const char* const kGossip[] = {"auvmap/measurement", "auvmap/repair", "auvmap/repair_request", "auvmap/digest"};
// Written by the simulator (or a vehicle's own navigation and sensors) in
// each vehicle's partition, for that vehicle's agent.
const char* const kToVehicle[] = {"auvmap/nav", "auvmap/sample"};
// Written by an agent in its vehicle's partition, for the simulator.
const char* const kFromAgent[] = {"auvmap/actuators", "auvmap/setpoints", "auvmap/modem_tx"};
// Written by an agent in its vehicle's partition, for every peer.
const char* const kAgentNews[] = {"auvmap/plan", "auvmap/status"};

template <std::size_t N>
void Add(std::vector<std::string>& to, const char* const (&names)[N]) {
  for (const char* n : names) to.emplace_back(n);
}

template <std::size_t... N>
std::vector<std::string> Topics(const char* const (&... lists)[N]) {
  std::vector<std::string> to;
  (Add(to, lists), ...);
  return to;
}

// Runs argv (no shell); returns its standard output. \throws InputError
// with openssl's own message when it fails.
std::string Run(const std::vector<std::string>& argv) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(out[1], 1);
    dup2(err[1], 2);
    close(out[0]);
    close(err[0]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  auto drain = [](int fd) {
    std::string s;
    char buf[4096];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) s.append(buf, static_cast<std::size_t>(n));
    close(fd);
    return s;
  };
  const std::string text = drain(out[0]);  // openssl's output here is small: no deadlock on stderr
  const std::string errors = drain(err[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    throw InputError("`" + cmd + "` failed: " + errors);
  }
  return text;
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw InputError(path + ": cannot be written");
}

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else o += c;
  }
  return o;
}

std::string Utc(std::time_t t) {
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string Governance() {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- auvmap: one fleet's DDS Security governance (signed as governance.p7s). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string PermissionsXml(const std::string& name, const std::string& subject, std::time_t from, std::time_t until,
                           const std::vector<int>& vehicles) {
  const Permissions p = PermissionsFor(name, vehicles);
  std::ostringstream x;
  // The document travels in clear in the authentication handshake: the
  // grant is named by the certificate's random subject, not the role.
  x << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")"
    << Escape(subject.substr(subject.find('=') + 1)) << R"(">
      <subject_name>)"
    << Escape(subject) << R"(</subject_name>
      <validity><not_before>)"
    << Utc(from) << "</not_before><not_after>" << Utc(until) << R"(</not_after></validity>
)";
  // One rule per grant (certs.hpp's Grant). No partitions element: the
  // default partition alone (DDS Security 9.4.1.3.2.3.1.4).
  auto rule = [&](const char* what, const Grant& g) {
    x << "      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n";
    x << "        <" << what << ">\n          <topics>\n";
    for (const auto& t : g.topics) x << "            <topic>" << t << "</topic>\n";
    x << "          </topics>\n";
    if (!g.partitions.empty()) {
      x << "          <partitions>\n";
      for (const auto& part : g.partitions) x << "            <partition>" << part << "</partition>\n";
      x << "          </partitions>\n";
    }
    x << "        </" << what << ">\n      </allow_rule>\n";
  };
  for (const Grant& g : p.publish) rule("publish", g);
  for (const Grant& g : p.subscribe) rule("subscribe", g);
  x << R"(      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return x.str();
}

const char* const kOperatorToken = "operator.token";
const char* const kViewerToken = "viewer.token";

// The live view's HTTPS certificate, issued by the fleet's authority.
template <typename Key>
void MakeLiveViewCertificate(const std::string& dir, const std::string& days, const std::vector<std::string>& names,
                             Key&& key) {
  std::string san = "DNS:localhost,IP:127.0.0.1,IP:::1";
  for (const auto& n : names) {
    const bool ip = n.find_first_not_of("0123456789.") == std::string::npos || n.find(':') != std::string::npos;
    if (n.empty() || n.find_first_of(", \t\n") != std::string::npos)
      throw InputError("--http-name = '" + n + "': must be one host name or address");
    san += std::string(ip ? ",IP:" : ",DNS:") + n;
  }
  key(dir + "liveview.key", "P-256");
  Run({"openssl", "req", "-new", "-key", dir + "liveview.key", "-subj", "/CN=auvmap live view", "-out", dir + "liveview.csr"});
  Write(dir + "liveview.ext", "basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature\n"
                              "extendedKeyUsage=serverAuth\nsubjectAltName=" + san + "\n");
  Run({"openssl", "x509", "-req", "-in", dir + "liveview.csr", "-CA", dir + security::kCaFile, "-CAkey",
       dir + security::kCaKeyFile, "-set_serial", "1000", "-days", days, "-sha256", "-extfile", dir + "liveview.ext",
       "-out", dir + "liveview.pem"});
  std::remove((dir + "liveview.csr").c_str());
  std::remove((dir + "liveview.ext").c_str());
}

bool Exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

}  // namespace

Permissions PermissionsFor(const std::string& participant, const std::vector<int>& vehicles) {
  const std::string every = partition::kEveryVehicle;
  Permissions p;
  if (participant == "sim") {
    std::vector<std::string> fleet, heard;
    for (int id : vehicles) fleet.push_back(partition::Of(id));
    heard = fleet;
    heard.push_back(partition::kFieldServer);  // the shore gateway's modem
    p.publish = {{Topics(kFleetWide), {}}, {Topics(kToVehicle), fleet}, {{"auvmap/modem_rx"}, heard}};
    p.subscribe = {{Topics(kFromAgent), fleet}};
  } else if (participant == "fieldserver" || participant == "operator") {
    if (participant == "fieldserver")
      p.publish = {{Topics(kGossip), {}}, {{"auvmap/weights", "auvmap/withdrawals"}, {}}};  // it answers repair requests; its live view is a console
    else
      p.publish = {{{"auvmap/weights", "auvmap/withdrawals"}, {}}};
    std::vector<std::string> shared = Topics(kFleetWide, kGossip);
    shared.push_back("auvmap/weights");
    shared.push_back("auvmap/withdrawals");
    p.subscribe = {{shared, {}}, {Topics(kToVehicle, kAgentNews), {every}}};
    if (participant == "fieldserver") p.subscribe.push_back({{"auvmap/modem_rx"}, {partition::kFieldServer}});
  } else if (participant.rfind("agent-", 0) == 0 && participant.size() > 6 && participant.size() <= 11 &&
             participant.find_first_not_of("0123456789", 6) == std::string::npos) {
    const std::string own = partition::Of(std::stoi(participant.substr(6)));
    p.publish = {{Topics(kGossip), {}}, {Topics(kFromAgent, kAgentNews), {own}}};
    std::vector<std::string> shared = Topics(kGossip);
    for (const char* t : {"auvmap/clock", "auvmap/weights", "auvmap/links", "auvmap/withdrawals"}) shared.emplace_back(t);
    std::vector<std::string> mine = Topics(kToVehicle);
    mine.push_back("auvmap/modem_rx");
    p.subscribe = {{shared, {}}, {mine, {own}}, {Topics(kAgentNews), {every}}};
  } else {
    throw InputError("participant = " + participant + ": must be sim, fieldserver, operator or agent-<id>");
  }
  return p;
}

bool IsScenario(const std::string& file) {
  try {
    const YAML::Node root = YAML::LoadFile(file);
    return root.IsMap() && !root["hosts"] && root["vehicles"];
  } catch (const YAML::Exception&) {
    return false;  // the fleet loader says what is wrong
  }
}

std::vector<std::string> FleetParticipants(const std::string& fleet_file) {
  std::vector<std::string> names = {security::kSimIdentity, security::kFieldServerIdentity};
  std::set<int> agents;
  if (IsScenario(fleet_file)) {
    for (const auto& v : LoadScenario(fleet_file).vehicles) agents.insert(v.id);
  } else {
    for (const auto& h : LoadFleet(fleet_file).hosts)
      for (const auto& r : h.runs)
        if (r.rfind("agent:", 0) == 0) agents.insert(std::stoi(r.substr(6)));
  }
  for (int id : agents) names.push_back(security::AgentIdentity(id));
  names.push_back(security::kOperatorIdentity);
  return names;
}

int RunCerts(const CertsOptions& o, std::ostream& log) {
  if (o.out.empty()) throw InputError("--out: must name a directory");
  if (o.valid_days < 1 || o.valid_days > 36500)
    throw InputError("--valid-days = " + std::to_string(o.valid_days) + ": must be in [1, 36500]");
  const std::vector<std::string> names = FleetParticipants(o.fleet);
  std::vector<int> vehicles;
  for (const auto& n : names)
    if (security::IsAgentIdentity(n)) vehicles.push_back(std::stoi(n.substr(6)));
  // Every subject is a random name: the identity tokens of the
  // participants' announcements, which DDS Security leaves in clear, carry
  // the certificate's and the authority's subject, and must not say which
  // vehicle or role a participant is.
  auto opaque = [] {
    std::string hex = Run({"openssl", "rand", "-hex", "16"});
    while (!hex.empty() && (hex.back() == '\n' || hex.back() == '\r')) hex.pop_back();
    return hex;
  };
  if (mkdir(o.out.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("--out = " + o.out + ": cannot be created: " + std::strerror(errno));
  const std::string dir = o.out + "/";
  if (!o.overwrite && Exists(dir + security::kCaFile))
    throw InputError("--out = " + o.out + ": already holds a fleet's certificates (ca.pem); pass --overwrite to replace them");
  const mode_t old_mask = umask(022);
  const std::string days = std::to_string(o.valid_days);
  // A private key, readable by its owner only.
  auto key = [&](const std::string& path, const char* algorithm) {
    umask(077);
    if (std::string(algorithm) == "ed25519")
      Run({"openssl", "genpkey", "-algorithm", "ed25519", "-out", path});
    else
      Run({"openssl", "genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", path});
    umask(022);
  };
  try {
    key(dir + security::kCaKeyFile, "P-256");
    Run({"openssl", "req", "-x509", "-new", "-key", dir + security::kCaKeyFile, "-sha256", "-days", days, "-subj",
         "/CN=" + opaque(), "-out", dir + security::kCaFile});
    const std::time_t now = std::time(nullptr);
    const std::time_t until = now + static_cast<std::time_t>(o.valid_days) * 86400;
    Write(dir + "governance.xml", Governance());
    Run({"openssl", "smime", "-sign", "-in", dir + "governance.xml", "-text", "-out", dir + security::kGovernanceFile,
         "-signer", dir + security::kCaFile, "-inkey", dir + security::kCaKeyFile});
    int serial = 1;
    // Which random subject is which participant: for the operator's audit
    // and withdrawals; it stays on shore.
    std::ofstream names_file(dir + kIdentitiesFile);
    for (const auto& name : names) {
      key(dir + security::PrivateKeyFile(name), "P-256");
      Run({"openssl", "req", "-new", "-key", dir + security::PrivateKeyFile(name), "-subj", "/CN=" + opaque(), "-out",
           dir + name + ".csr"});
      Run({"openssl", "x509", "-req", "-in", dir + name + ".csr", "-CA", dir + security::kCaFile, "-CAkey", dir + security::kCaKeyFile,
           "-set_serial", std::to_string(++serial), "-days", days, "-sha256", "-out", dir + security::CertificateFile(name)});
      std::remove((dir + name + ".csr").c_str());
      std::string subject = Run({"openssl", "x509", "-in", dir + security::CertificateFile(name), "-noout", "-subject", "-nameopt", "RFC2253"});
      subject = subject.substr(subject.find('=') + 1);  // "subject=CN=..."
      while (!subject.empty() && (subject.back() == '\n' || subject.back() == '\r')) subject.pop_back();
      Write(dir + name + ".permissions.xml", PermissionsXml(name, subject, now - 3600, until, vehicles));
      names_file << name << " " << subject << "\n";
      Run({"openssl", "smime", "-sign", "-in", dir + name + ".permissions.xml", "-text", "-out",
           dir + security::PermissionsFile(name), "-signer", dir + security::kCaFile, "-inkey", dir + security::kCaKeyFile});
      if (security::IsAgentIdentity(name)) {  // the key its measurements are signed with
        key(dir + security::SigningKeyFile(name), "ed25519");
        Run({"openssl", "pkey", "-in", dir + security::SigningKeyFile(name), "-pubout", "-out",
             dir + security::SigningPublicKeyFile(name)});
      }
    }
    names_file.close();
    if (!names_file) throw InputError(dir + kIdentitiesFile + ": cannot be written");
    MakeLiveViewCertificate(dir, days, o.http_names, key);
    for (const char* token : {kOperatorToken, kViewerToken}) {
      umask(077);
      Write(dir + token, Run({"openssl", "rand", "-base64", "24"}));
      umask(022);
    }
  } catch (...) {
    umask(old_mask);
    throw;
  }
  umask(old_mask);
  log << "auvmap certs: " << names.size() << " identities (";
  for (std::size_t i = 0; i < names.size(); ++i) log << (i ? ", " : "") << names[i];
  log << ") valid " << o.valid_days << " days, the live view's certificate and tokens, in " << o.out << "\n";
  return 0;
}

namespace {

std::string Chomp(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// The CRL of every certificate the authority's database holds revoked,
// with `identity`'s revoked now (once).
void RevokeAndListRevoked(const std::string& dir, const std::string& identity, int crl_days) {
  const std::string db = dir + "ca-db/";
  if (mkdir(db.c_str(), 0700) != 0 && errno != EEXIST)
    throw InputError(db + ": cannot be created: " + std::strerror(errno));
  if (!Exists(db + "index.txt")) Write(db + "index.txt", "");
  if (!Exists(db + "crlnumber")) Write(db + "crlnumber", "01\n");
  Write(db + "ca.cnf", "[ca]\ndefault_ca = fleet\n[fleet]\ndatabase = " + db + "index.txt\ncrlnumber = " + db +
                           "crlnumber\ndefault_md = sha256\nunique_subject = no\ndefault_crl_days = " +
                           std::to_string(crl_days) + "\n");
  const std::string serial =
      Chomp(Run({"openssl", "x509", "-in", dir + security::CertificateFile(identity), "-noout", "-serial"}));
  const std::string hex = serial.substr(serial.find('=') + 1);
  if (ReadTextFile(db + "index.txt", "the authority's database").find("\t" + hex + "\t") == std::string::npos)
    Run({"openssl", "ca", "-config", db + "ca.cnf", "-keyfile", dir + security::kCaKeyFile, "-cert",
         dir + security::kCaFile, "-revoke", dir + security::CertificateFile(identity), "-crl_reason", "keyCompromise"});
  Run({"openssl", "ca", "-config", db + "ca.cnf", "-keyfile", dir + security::kCaKeyFile, "-cert", dir + security::kCaFile,
       "-gencrl", "-out", dir + security::kRevocationFile});
}

// The files to a running mission's live view (POST /api/withdrawals).
void SendWithdrawals(const WithdrawOptions& o, std::ostream& log) {
  if (o.token_file.empty()) throw InputError("--send = " + o.send + ": needs the operator's token (--token-file)");
  const std::string token = ReadToken("--token-file", o.token_file);
  std::string base = o.send;
  const auto scheme = base.find("://");
  if (scheme == std::string::npos) throw InputError("--send = " + o.send + ": must be the live view's https://HOST:PORT/");
  const auto path = base.find('/', scheme + 3);
  if (path != std::string::npos) base = base.substr(0, path);
  httplib::Client c(base);
  if (base.rfind("https://", 0) == 0) {
    c.set_ca_cert_path((o.dir + "/" + security::kCaFile).c_str());
    c.enable_server_certificate_verification(true);
  }
  c.set_connection_timeout(10);
  c.set_read_timeout(10);
  const nlohmann::json body = {
      {"signed_list", ReadTextFile(o.dir + "/" + security::kWithdrawnFile, "withdrawal list")},
      {"crl", ReadTextFile(o.dir + "/" + security::kRevocationFile, "revocation list")}};
  const auto r = c.Post("/api/withdrawals", {{"Authorization", "Bearer " + token}}, body.dump(), "application/json");
  if (!r) throw InputError("--send = " + o.send + ": no answer (" + httplib::to_string(r.error()) + ")");
  if (r->status != 200) throw InputError("--send = " + o.send + ": refused (" + std::to_string(r->status) + "): " + r->body);
  log << "auvmap withdraw: sent to " << base << ": " << r->body << "\n";
}

}  // namespace

int RunWithdraw(const WithdrawOptions& o, std::ostream& log) {
  if (o.dir.empty()) throw InputError("dir: must name the fleet's certificates directory");
  const std::string dir = o.dir + "/";
  if (!Exists(dir + security::kCaKeyFile))
    throw InputError("dir = " + o.dir + ": holds no ca.key: withdraw where the fleet's authority is (on shore)");
  if (!security::IsAgentIdentity(o.identity) || !Exists(dir + security::CertificateFile(o.identity)) ||
      !Exists(dir + security::SigningPublicKeyFile(o.identity)))
    throw InputError("identity = " + o.identity + ": must be a vehicle's agent-<id> with its certificate and signing key in " +
                     o.dir);
  if (!(o.from_t_s >= 0.0) || !std::isfinite(o.from_t_s))
    throw InputError("--from-t = " + std::to_string(o.from_t_s) + ": must be a mission time >= 0 s");
  if (o.crl_days < 1 || o.crl_days > 36500)
    throw InputError("--crl-days = " + std::to_string(o.crl_days) + ": must be in [1, 36500]");
  // The list's text beside its signed copy (withdrawn.p7s), each call the
  // next revision.
  const std::string text = dir + "withdrawn.txt";
  WithdrawalList list;
  if (Exists(text)) list = ParseWithdrawals(ReadTextFile(text, "withdrawal list"), text);
  ++list.revision;
  std::string subject = Chomp(Run({"openssl", "x509", "-in", dir + security::CertificateFile(o.identity), "-noout",
                                   "-subject", "-nameopt", "RFC2253"}));
  subject = subject.substr(subject.find('=') + 1);
  Withdrawal w{o.identity, subject, KeyFingerprint(dir + security::SigningPublicKeyFile(o.identity)), o.from_t_s};
  auto it = std::find_if(list.entries.begin(), list.entries.end(), [&](const Withdrawal& e) { return e.identity == o.identity; });
  if (it != list.entries.end())
    *it = w;
  else
    list.entries.push_back(w);
  Write(text, FormatWithdrawals(list));
  Run({"openssl", "smime", "-sign", "-in", text, "-text", "-out", dir + security::kWithdrawnFile, "-signer",
       dir + security::kCaFile, "-inkey", dir + security::kCaKeyFile});
  RevokeAndListRevoked(dir, o.identity, o.crl_days);
  log << "auvmap withdraw: " << o.identity << " withdrawn from t = " << o.from_t_s << " s (revision " << list.revision
      << ", " << list.entries.size() << " withdrawn): " << o.dir << "/" << security::kWithdrawnFile << " and " << o.dir
      << "/" << security::kRevocationFile << "; deploy both into every participant's security directory\n";
  if (!o.send.empty()) SendWithdrawals(o, log);
  return 0;
}

}  // namespace auvmap::tools
