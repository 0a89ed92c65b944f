#include "auvmap/common/signing.hpp"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/security_files.hpp"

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
    case SignatureCheck::kWithdrawn: return "signed by a key the fleet's authority withdrew, after its withdrawal time";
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
    fingerprints_[static_cast<std::uint16_t>(id)] = KeyFingerprint(dir + "/" + n);
  }
  if (keys_.empty())
    throw InputError("--security = " + dir + ": holds no agent-<id>.sign.pub (make the files with `auvmap certs`)");
  const std::string list_file = dir + "/" + security::kWithdrawnFile;
  if (::access(list_file.c_str(), F_OK) == 0)
    Withdraw(ParseWithdrawals(
        VerifiedContent(ReadTextFile(list_file, "withdrawal list"), dir + "/" + security::kCaFile, list_file), list_file));
}

bool MeasurementVerifier::Withdraw(const WithdrawalList& list) {
  if (list.revision <= withdrawals_.revision && withdrawals_.revision > 0) return false;
  withdrawals_ = list;
  withdrawn_from_.clear();
  for (const Withdrawal& w : list.entries)
    for (const auto& [origin, fingerprint] : fingerprints_)
      if (fingerprint == w.signing_key_sha256) withdrawn_from_[origin] = w.from_t_s;
  return true;
}

std::optional<double> MeasurementVerifier::WithdrawnFrom(std::uint16_t origin) const {
  const auto it = withdrawn_from_.find(origin);
  if (it == withdrawn_from_.end()) return std::nullopt;
  return it->second;
}
MeasurementVerifier::~MeasurementVerifier() = default;

SignatureCheck MeasurementVerifier::Verify(const PointMeasurement& m) const {
  if (!IsSigned(m)) return SignatureCheck::kUnsigned;
  const SignatureCheck c = VerifyBytes(m.origin, SignedBytes(m), m.signature);
  const auto from = WithdrawnFrom(m.origin);
  return c == SignatureCheck::kValid && from && m.t_s >= *from ? SignatureCheck::kWithdrawn : c;
}

std::string MeasurementVerifier::WhyNot(std::uint16_t origin, const std::vector<std::uint8_t>& msg,
                                        const std::array<std::uint8_t, 64>& signature) const {
  const SignatureCheck c = VerifyBytes(origin, msg, signature);
  if (c == SignatureCheck::kValid && WithdrawnFrom(origin))
    return "its origin's key was withdrawn by the fleet's authority (an acoustic batch carries no times to check one "
           "by one: every batch of a withdrawn key is refused)";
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

std::string VerifiedContent(const std::string& smime, const std::string& ca_pem_file, const std::string& where) {
  const auto fail = [&](const std::string& why) { return InputError(where + ": " + why); };
  std::unique_ptr<X509_STORE, decltype(&X509_STORE_free)> store(X509_STORE_new(), X509_STORE_free);
  std::FILE* f = std::fopen(ca_pem_file.c_str(), "r");
  if (!f) throw fail("the authority " + ca_pem_file + " cannot be read");
  X509* ca = PEM_read_X509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (!ca || !store || X509_STORE_add_cert(store.get(), ca) != 1) {
    X509_free(ca);
    throw fail(ca_pem_file + ": not a PEM certificate");
  }
  X509_free(ca);
  std::unique_ptr<BIO, decltype(&BIO_free)> in(BIO_new_mem_buf(smime.data(), static_cast<int>(smime.size())), BIO_free);
  BIO* content = nullptr;
  std::unique_ptr<PKCS7, decltype(&PKCS7_free)> p7(SMIME_read_PKCS7(in.get(), &content), PKCS7_free);
  std::unique_ptr<BIO, decltype(&BIO_free)> content_owner(content, BIO_free);
  if (!p7) throw fail("not an S/MIME signed document");
  std::unique_ptr<BIO, decltype(&BIO_free)> out(BIO_new(BIO_s_mem()), BIO_free);
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    throw fail("its signature is not the fleet authority's (" + ca_pem_file + "), or it was altered");
  char* data = nullptr;
  const long len = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(len));
}

std::string KeyFingerprint(const std::string& public_key_pem_file) {
  std::FILE* f = std::fopen(public_key_pem_file.c_str(), "r");
  if (!f) throw InputError(public_key_pem_file + ": cannot be read");
  EVP_PKEY* key = PEM_read_PUBKEY(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (!key) throw InputError(public_key_pem_file + ": must be a public key in PEM");
  unsigned char* der = nullptr;
  const int len = i2d_PUBKEY(key, &der);
  EVP_PKEY_free(key);
  if (len <= 0) throw InputError(public_key_pem_file + ": cannot be encoded");
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int md_len = 0;
  const bool ok = EVP_Digest(der, static_cast<std::size_t>(len), md, &md_len, EVP_sha256(), nullptr) == 1;
  OPENSSL_free(der);
  AUVMAP_DEMAND(ok);
  static const char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < md_len; ++i) {
    hex += kHex[md[i] >> 4];
    hex += kHex[md[i] & 15];
  }
  return hex;
}

}  // namespace auvmap
