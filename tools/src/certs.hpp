#pragma once
/// \file
/// `auvmap certs FLEET.yaml --out DIR`: the files DDS Security needs for one
/// fleet (a fleet file, or a scenario for the single-host `auvmap run`) (Fast DDS's built-in plugins: PKI-DH authentication,
/// Access-Permissions, AES-GCM-GMAC), made and signed with the openssl
/// command:
///
/// - `ca.key`, `ca.pem`: the fleet's certificate authority (ECDSA P-256,
///   self-signed), which issues the identities and signs the documents;
/// - per participant `<name>.key` and `<name>.pem` (ECDSA P-256, subject
///   `CN=<name>,O=auvmap <fleet>`), the names being `sim`, `fieldserver`,
///   `agent-<id>` for each vehicle of the fleet, and `operator`;
/// - `governance.xml` and its signed `governance.p7s` (S/MIME): no
///   unauthenticated participant joins; discovery, liveliness and every
///   topic's data and metadata encrypted; read and write access checked;
/// - per vehicle `agent-<id>.sign.key` and `.sign.pub`: the Ed25519 key
///   pair its measurements are signed with, end to end (signing.hpp);
/// - per participant `<name>.permissions.xml` and `.p7s`: its grant, the
///   topics its role may publish and subscribe (PermissionsFor), anything
///   else denied. The subject name is the certificate's own, as openssl
///   prints it in RFC 2253 order, the form Fast DDS compares.
///
/// Keys are written readable by their owner only. Existing files in DIR
/// are refused unless `overwrite`.
#include <ostream>
#include <string>
#include <vector>

namespace auvmap::tools {

/// What one role may publish and subscribe: topic names in the default
/// partition, and the vehicles' own topics (navigation, samples) in the
/// vehicles' partitions that `vehicles` names (vehicle-* for every one,
/// vehicle-<id> for one agent's own).
struct Permissions {
  std::vector<std::string> publish, subscribe;
  std::vector<std::string> publish_vehicle, subscribe_vehicle;
  std::string vehicles;
};

/// The role of a participant name: sim, fieldserver, operator, agent-<id>.
/// \throws InputError for any other name.
Permissions PermissionsFor(const std::string& participant);

struct CertsOptions {
  std::string fleet;  ///< fleet YAML file
  std::string out;    ///< directory to write
  int valid_days = 365;
  bool overwrite = false;
};

/// \throws InputError for a bad fleet file, an existing output or a
/// failing openssl (with its message).
int RunCerts(const CertsOptions& o, std::ostream& log);

/// The participant names of a fleet file (its hosts' agents) or of a
/// scenario (its vehicles), in the order above.
std::vector<std::string> FleetParticipants(const std::string& fleet_file);

}  // namespace auvmap::tools
