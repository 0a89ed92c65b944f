#include "auvmap/common/signing.hpp"

#include <dirent.h>

#include <cstdio>
#include <cstring>

#include <openssl/evp.h>
#include <openssl/pem.h>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

constexpr char kTag[] = "auvmap measurement v1";

void PutU64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 7; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void PutDouble(std::vector<std::uint8_t>& out, double d) {
  std::uint64_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  PutU64(out, bits);
}

EVP_PKEY* ReadKey(const std::string& path, bool private_key) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) throw InputError(path + ": cannot be read");
  EVP_PKEY* key = private_key ? PEM_read_PrivateKey(f, nullptr, nullptr, nullptr)
                              : PEM_read_PUBKEY(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (!key || EVP_PKEY_base_id(key) != EVP_PKEY_ED25519) {
    EVP_PKEY_free(key);
    throw InputError(path + ": must be an Ed25519 " + (private_key ? "private" : "public") + " key in PEM");
  }
  return key;
}

}  // namespace

std::vector<std::uint8_t> SignedBytes(const PointMeasurement& m) {
  std::vector<std::uint8_t> out(kTag, kTag + sizeof kTag);  // with its terminating zero
  out.push_back(static_cast<std::uint8_t>(m.origin >> 8));
  out.push_back(static_cast<std::uint8_t>(m.origin));
  PutU64(out, m.seq);
  PutDouble(out, m.t_s);
  for (int a = 0; a < 3; ++a) PutDouble(out, m.p_W[a]);
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) PutDouble(out, m.p_cov(r, c));
  PutDouble(out, m.value);
  PutDouble(out, m.noise_variance);
  return out;
}

struct MeasurementSigner::Key {
  EVP_PKEY* pkey = nullptr;
  ~Key() { EVP_PKEY_free(pkey); }
};

MeasurementSigner::MeasurementSigner(std::uint16_t origin, const std::string& private_key_pem)
    : origin_(origin), key_(std::make_unique<Key>()) {
  key_->pkey = ReadKey(private_key_pem, true);
}
MeasurementSigner::~MeasurementSigner() = default;

void MeasurementSigner::Sign(PointMeasurement& m) const {
  AUVMAP_DEMAND(m.origin == origin_);
  m.signature = SignBytes(SignedBytes(m));
}

std::array<std::uint8_t, 64> MeasurementSigner::SignBytes(const std::vector<std::uint8_t>& msg) const {
  std::array<std::uint8_t, 64> sig{};
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  std::size_t len = sig.size();
  const bool ok = ctx && EVP_DigestSignInit(ctx, nullptr, nullptr, nullptr, key_->pkey) == 1 &&
                  EVP_DigestSign(ctx, sig.data(), &len, msg.data(), msg.size()) == 1 && len == 64;
  EVP_MD_CTX_free(ctx);
  AUVMAP_DEMAND(ok);  // Ed25519 signing cannot fail with a loaded key
  return sig;
}

const char* ToString(SignatureCheck c) {
  switch (c) {
    case SignatureCheck::kValid: return "valid";
    case SignatureCheck::kUnsigned: return "unsigned";
    case SignatureCheck::kUnknownOrigin: return "no key for its origin";
    case SignatureCheck::kInvalid: return "signature does not verify";
  }
  return "?";
}

struct MeasurementVerifier::Key {
  EVP_PKEY* pkey = nullptr;
  ~Key() { EVP_PKEY_free(pkey); }
};

MeasurementVerifier::MeasurementVerifier(const std::string& dir) {
  DIR* d = opendir(dir.c_str());
  if (!d) throw InputError("--security = " + dir + ": cannot be read");
  std::vector<std::string> names;
  while (const dirent* e = readdir(d)) names.emplace_back(e->d_name);
  closedir(d);
  for (const std::string& n : names) {
    unsigned id = 0;
    char rest[16] = {0};
    if (std::sscanf(n.c_str(), "agent-%u.sign.pu%1s", &id, rest) != 2 || n != "agent-" + std::to_string(id) + ".sign.pub")
      continue;
    if (id < 1 || id > 65535) throw InputError(dir + "/" + n + ": vehicle id " + std::to_string(id) + ": must be in [1, 65535]");
    auto key = std::make_unique<Key>();
    key->pkey = ReadKey(dir + "/" + n, false);
    keys_[static_cast<std::uint16_t>(id)] = std::move(key);
  }
  if (keys_.empty())
    throw InputError("--security = " + dir + ": holds no agent-<id>.sign.pub (make the files with `auvmap certs`)");
}
MeasurementVerifier::~MeasurementVerifier() = default;

SignatureCheck MeasurementVerifier::Verify(const PointMeasurement& m) const {
  if (!IsSigned(m)) return SignatureCheck::kUnsigned;
  return VerifyBytes(m.origin, SignedBytes(m), m.signature);
}

std::string MeasurementVerifier::WhyNot(std::uint16_t origin, const std::vector<std::uint8_t>& msg,
                                        const std::array<std::uint8_t, 64>& signature) const {
  const SignatureCheck c = VerifyBytes(origin, msg, signature);
  return c == SignatureCheck::kValid ? std::string() : std::string(ToString(c));
}

SignatureCheck MeasurementVerifier::VerifyBytes(std::uint16_t origin, const std::vector<std::uint8_t>& msg,
                                                const std::array<std::uint8_t, 64>& signature) const {
  const auto it = keys_.find(origin);
  if (it == keys_.end()) return SignatureCheck::kUnknownOrigin;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  const bool ok = ctx && EVP_DigestVerifyInit(ctx, nullptr, nullptr, nullptr, it->second->pkey) == 1 &&
                  EVP_DigestVerify(ctx, signature.data(), signature.size(), msg.data(), msg.size()) == 1;
  EVP_MD_CTX_free(ctx);
  return ok ? SignatureCheck::kValid : SignatureCheck::kInvalid;
}

}  // namespace auvmap
