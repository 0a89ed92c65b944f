#pragma once
/// \file
/// The names of the DDS Security and signing files, made in this one place
/// for `auvmap certs` (which writes them), the participants and signers
/// (which read them) and the launcher (which checks them before a mission).
///
/// In a security directory:
/// - ca.pem (and ca.key, on shore only): the fleet's authority;
/// - governance.p7s: the signed domain governance;
/// - per identity (sim, fieldserver, agent-<id>): <identity>.pem (its
///   certificate), .key (its private key), .permissions.p7s (its signed
///   permissions);
/// - per vehicle: agent-<id>.sign.key and agent-<id>.sign.pub, the Ed25519
///   pair its measurements are signed with.
/// Header-only; names only, no file is touched.

#include <string>
#include <vector>

namespace auvmap::security {

inline const char* const kCaFile = "ca.pem";
inline const char* const kCaKeyFile = "ca.key";
inline const char* const kGovernanceFile = "governance.p7s";
/// Optional, from `auvmap withdraw`: the withdrawn identities' certificate
/// revocation list (DDS handshakes) and the signed list of withdrawn
/// signing keys (measurements).
inline const char* const kRevocationFile = "crl.pem";
inline const char* const kWithdrawnFile = "withdrawn.p7s";
inline const char* const kSimIdentity = "sim";
inline const char* const kFieldServerIdentity = "fieldserver";
/// The operator console's identity (it may publish the mission weights).
inline const char* const kOperatorIdentity = "operator";

/// The identity of vehicle id's agent: "agent-<id>".
inline std::string AgentIdentity(int id) { return "agent-" + std::to_string(id); }
inline std::string CertificateFile(const std::string& identity) { return identity + ".pem"; }
inline std::string PrivateKeyFile(const std::string& identity) { return identity + ".key"; }
inline std::string PermissionsFile(const std::string& identity) { return identity + ".permissions.p7s"; }
/// The signing pair of an agent identity, or of vehicle id's agent.
inline std::string SigningKeyFile(const std::string& identity) { return identity + ".sign.key"; }
inline std::string SigningPublicKeyFile(const std::string& identity) { return identity + ".sign.pub"; }
inline std::string SigningKeyFile(int id) { return SigningKeyFile(AgentIdentity(id)); }
inline std::string SigningPublicKeyFile(int id) { return SigningPublicKeyFile(AgentIdentity(id)); }
/// Whether an identity is a vehicle's agent (it signs its measurements).
inline bool IsAgentIdentity(const std::string& identity) { return identity.rfind("agent-", 0) == 0; }

/// What one participant of the given identity needs in its directory.
inline std::vector<std::string> ParticipantFiles(const std::string& identity) {
  return {kCaFile, kGovernanceFile, CertificateFile(identity), PrivateKeyFile(identity), PermissionsFile(identity)};
}

/// Every file a mission of these vehicles needs: the authority and
/// governance, each identity's, each vehicle's signing pair.
inline std::vector<std::string> MissionFiles(const std::vector<int>& vehicle_ids) {
  std::vector<std::string> files = {kCaFile, kGovernanceFile};
  std::vector<std::string> who = {kSimIdentity, kFieldServerIdentity};
  for (int id : vehicle_ids) who.push_back(AgentIdentity(id));
  for (const auto& w : who)
    for (const auto& f : {CertificateFile(w), PrivateKeyFile(w), PermissionsFile(w)}) files.push_back(f);
  for (int id : vehicle_ids) {
    files.push_back(SigningKeyFile(id));
    files.push_back(SigningPublicKeyFile(id));
  }
  return files;
}

}  // namespace auvmap::security
