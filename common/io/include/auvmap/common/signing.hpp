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
#include <string>
#include <vector>

#include "auvmap/common/field_map.hpp"

namespace auvmap {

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

enum class SignatureCheck { kValid, kUnsigned, kUnknownOrigin, kInvalid };
const char* ToString(SignatureCheck c);

class MeasurementVerifier {
 public:
  /// Reads every agent-<id>.sign.pub in `dir`. \throws InputError for a
  /// file that is not an Ed25519 public key, or when there is none.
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

 private:
  struct Key;
  std::map<std::uint16_t, std::unique_ptr<Key>> keys_;
};

}  // namespace auvmap
