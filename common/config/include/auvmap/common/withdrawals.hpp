#pragma once
/// \file
/// Withdrawn identities and signing keys: the fleet authority's signed
/// list of what no participant may trust any more, from a given mission
/// time on (a lost or captured vehicle).
///
/// The list is a text document (`withdrawn.txt`), signed by the fleet's
/// authority as S/MIME (`withdrawn.p7s`, as `auvmap withdraw` writes it):
///
///     auvmap withdrawals v1
///     revision 2
///     withdraw agent-2 subject=CN=... signing_key_sha256=<64 hex> from_t_s=30
///
/// one `withdraw` line per identity: its name, its certificate's subject,
/// the SHA-256 of its Ed25519 signing key (the public key's DER) and the
/// mission time from which its measurements are refused. The DDS side is
/// a certificate revocation list of the same identities (`crl.pem`),
/// which Fast DDS checks at each handshake.
///
/// Pure: the signature is checked by VerifiedContent and the keys'
/// fingerprints made by KeyFingerprint (signing.hpp).

#include <cstdint>
#include <string>
#include <vector>

namespace auvmap {

struct Withdrawal {
  std::string identity;            ///< agent-<id>
  std::string subject;             ///< the certificate's, RFC 2253
  std::string signing_key_sha256;  ///< 64 hex digits
  double from_t_s = 0.0;           ///< mission time from which it is refused
};

struct WithdrawalList {
  std::uint32_t revision = 0;
  std::vector<Withdrawal> entries;
};

/// The list in its text form. \throws InputError naming `where`, the line,
/// the field, the value and the rule.
WithdrawalList ParseWithdrawals(const std::string& text, const std::string& where);
std::string FormatWithdrawals(const WithdrawalList& list);

/// A certificate subject in one form whichever way it was printed:
/// OpenSSL's one-line form, most significant first (`/O=Fleet/CN=x`, as
/// Fast DDS's identity tokens carry it), or RFC 2253, least significant
/// first (`CN=x,O=Fleet`, as the list does). The result is the one-line
/// form with attribute types upper-cased and RFC 2253's escapes undone;
/// empty when `name` is neither (an attribute without '=', an empty
/// type). A value holding '/' cannot be told apart in the one-line form;
/// `auvmap certs` makes subjects of hex digits only.
std::string SubjectKey(const std::string& name);

}  // namespace auvmap
