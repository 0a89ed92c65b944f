#pragma once
/// \file
/// End-to-end authenticity of measurements: each origin signs its own
/// measurements with Ed25519, every receiver verifies before applying, and
/// relays (repair answers, journals, the store) pass the signature on
/// unchanged. DDS Security proves who sent a message, not who took the
/// measurement inside a relayed batch; this proves the latter.
///
/// What is signed: SignedBytes(m), a fixed encoding of origin, seq, t_s,
/// p_W, the upper triangle of p_cov, value and noise_variance (big-endian
/// integers, IEEE-754 bits of the doubles) after a tag naming the format,
/// so a signature covers exactly the fields a map uses, on every machine.
///
/// Keys: `auvmap certs` writes per vehicle agent-<id>.sign.key (Ed25519,
/// PEM, readable by its owner only) and agent-<id>.sign.pub; a verifier
/// reads every agent-<id>.sign.pub of the directory.
///
/// Thread safety: a signer or verifier is used by one thread.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/withdrawals.hpp"

namespace auvmap {

/// The content of an S/MIME document signed (openssl smime -sign -text)
/// by the authority of `ca_pem_file`. \throws InputError naming `where`
/// when it is not signed by that authority or was altered.
std::string VerifiedContent(const std::string& smime, const std::string& ca_pem_file, const std::string& where);

/// SHA-256 of a PEM public key's DER (SubjectPublicKeyInfo), 64 hex
/// digits. \throws InputError naming the file.
std::string KeyFingerprint(const std::string& public_key_pem_file);

/// The bytes an origin signs for one measurement.
std::vector<std::uint8_t> SignedBytes(const PointMeasurement& m);

class MeasurementSigner {
 public:
  /// \throws InputError naming the file when it is missing or not an
  /// Ed25519 private key.
  MeasurementSigner(std::uint16_t origin, const std::string& private_key_pem);
  ~MeasurementSigner();
  MeasurementSigner(const MeasurementSigner&) = delete;
  MeasurementSigner& operator=(const MeasurementSigner&) = delete;
  /// Fills m.signature. \pre m.origin is this signer's origin.
  void Sign(PointMeasurement& m) const;
  /// The origin's signature over any bytes (an acoustic batch's signing
  /// input, which begins with a tag of its own format).
  std::array<std::uint8_t, 64> SignBytes(const std::vector<std::uint8_t>& msg) const;

 private:
  struct Key;
  std::uint16_t origin_;
  std::unique_ptr<Key> key_;
};

/// kWithdrawn: a valid signature by a key the fleet's authority withdrew,
/// over a measurement taken at or after its withdrawal time.
enum class SignatureCheck { kValid, kUnsigned, kUnknownOrigin, kInvalid, kWithdrawn };
const char* ToString(SignatureCheck c);

class MeasurementVerifier {
 public:
  /// Reads every agent-<id>.sign.pub in `dir`, and the authority's list of
  /// withdrawn keys (withdrawn.p7s, checked against ca.pem) when there is
  /// one. \throws InputError for a file that is not an Ed25519 public key,
  /// when there is none, or for a withdrawal list that is not the
  /// authority's or not well formed.
  explicit MeasurementVerifier(const std::string& dir);
  ~MeasurementVerifier();
  MeasurementVerifier(const MeasurementVerifier&) = delete;
  MeasurementVerifier& operator=(const MeasurementVerifier&) = delete;
  /// kValid only for a signature of m's origin over SignedBytes(m).
  SignatureCheck Verify(const PointMeasurement& m) const;
  /// kValid only for a signature of `origin` over msg.
  SignatureCheck VerifyBytes(std::uint16_t origin, const std::vector<std::uint8_t>& msg,
                             const std::array<std::uint8_t, 64>& signature) const;
  /// VerifyBytes as a reason: empty when valid, else what is wrong (the
  /// acoustic batches' verifier).
  std::string WhyNot(std::uint16_t origin, const std::vector<std::uint8_t>& msg,
                     const std::array<std::uint8_t, 64>& signature) const;
  std::size_t origins() const { return keys_.size(); }

  /// Honours a (verified) withdrawal list: a measurement signed by a
  /// listed key and taken at or after its from_t_s is kWithdrawn from now
  /// on. A list of a lower revision than the one held is ignored (false).
  bool Withdraw(const WithdrawalList& list);
  const WithdrawalList& withdrawals() const { return withdrawals_; }
  /// The origin's withdrawal time, if its key is withdrawn.
  std::optional<double> WithdrawnFrom(std::uint16_t origin) const;

 private:
  struct Key;
  std::map<std::uint16_t, std::unique_ptr<Key>> keys_;
  std::map<std::uint16_t, std::string> fingerprints_;  // each key's SHA-256
  std::map<std::uint16_t, double> withdrawn_from_;
  WithdrawalList withdrawals_;
};

}  // namespace auvmap
