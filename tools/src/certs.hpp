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
///   `CN=` 32 random hex digits: the announcements DDS Security leaves in
///   clear carry it, so it says nothing of the role), the names being `sim`, `fieldserver`,
///   `agent-<id>` for each vehicle of the fleet, and `operator`;
/// - `governance.xml` and its signed `governance.p7s` (S/MIME): no
///   unauthenticated participant joins; discovery, liveliness and every
///   topic's data and metadata encrypted; read and write access checked;
/// - per vehicle `agent-<id>.sign.key` and `.sign.pub`: the Ed25519 key
///   pair its measurements are signed with, end to end (signing.hpp);
/// - `liveview.pem` and `liveview.key`: the live view's HTTPS certificate
///   (ECDSA P-256, issued by the fleet's authority for serverAuth, named
///   localhost, 127.0.0.1, ::1 and each of `http_names`);
/// - `operator.token` and `viewer.token`: the live view's two access
///   tokens (random, 32 characters), the operator's and a read-only one;
/// - `identities.txt`: which random certificate subject is which
///   participant (for the operator's audit; it stays on shore);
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

/// Topics one role may publish or subscribe in the given partitions (none:
/// the default partition alone). Each becomes an allow rule of its own:
/// Fast DDS's access control decides a topic by the first rule that names
/// it and then checks the partitions within that rule alone, so each topic
/// is in one grant per direction.
struct Grant {
  std::vector<std::string> topics;
  std::vector<std::string> partitions;
};

/// What one role may publish and subscribe.
struct Permissions {
  std::vector<Grant> publish, subscribe;
};

/// The grants of a participant name, for a fleet of `vehicles`:
/// - `agent-<id>`: the gossip in the default partition; its commands,
///   modem frames, plans and statuses in its own vehicle's partition alone;
///   its navigation, samples and modem's receptions from that partition;
///   every peer's plans and statuses;
/// - `sim`: the clock, truth and link table; each vehicle's navigation,
///   samples and modem receptions in its partition; the commands and modem
///   frames of the fleet's vehicles, each from its own partition;
/// - `fieldserver`: the gossip and the weights; reads everything but the
///   commands and the modems' traffic, and its own modem's receptions;
/// - `operator`: the weights; reads what the field server reads but its
///   modem.
/// \throws InputError for any other name.
Permissions PermissionsFor(const std::string& participant, const std::vector<int>& vehicles);

struct CertsOptions {
  std::string fleet;  ///< fleet YAML file
  std::string out;    ///< directory to write
  int valid_days = 365;
  bool overwrite = false;
  /// Names and addresses the live view is reached by beyond localhost
  /// (its certificate's subjectAltName has them, and localhost, 127.0.0.1
  /// and ::1).
  std::vector<std::string> http_names;
};

/// \throws InputError for a bad fleet file, an existing output or a
/// failing openssl (with its message).
int RunCerts(const CertsOptions& o, std::ostream& log);

/// `auvmap withdraw DIR IDENTITY --from-t S`: withdraws a vehicle's
/// identity and signing key, with the fleet's authority in DIR (ca.key):
/// adds it to `withdrawn.txt` (the next revision; a second withdrawal of
/// the same identity moves its time), signs the list as `withdrawn.p7s`,
/// revokes its certificate in the authority's database (`ca-db/`) and
/// writes the certificate revocation list `crl.pem`. Deploy both files
/// into every participant's security directory: a participant honours
/// them when it starts.
struct WithdrawOptions {
  std::string dir;
  std::string identity;  ///< agent-<id>
  double from_t_s = 0.0;
  int crl_days = 365;
  /// During a mission: the live view's address (https://HOST:PORT/) to
  /// send the files to, with the operator's token file; the field server
  /// honours them and publishes them to the fleet. Its certificate is
  /// checked against the fleet's authority (DIR/ca.pem).
  std::string send;
  std::string token_file;
};
/// \throws InputError naming the option, the value and the rule.
int RunWithdraw(const WithdrawOptions& o, std::ostream& log);

/// The participant names of a fleet file (its hosts' agents) or of a
/// scenario (its vehicles), in the order above.
std::vector<std::string> FleetParticipants(const std::string& fleet_file);

}  // namespace auvmap::tools
