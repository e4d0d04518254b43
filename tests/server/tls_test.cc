// TLS (SPEC §12): roomcatd with a certificate from its config serves only
// TLS; a client that trusts the certificate's CA gets answers, one that does
// not (or speaks plaintext) does not. The certificates are made here, with
// OpenSSL, so the test needs no files and no `openssl` command.

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "server/server.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::grpc::health::v1::HealthCheckResponse;
using ::roomcat::testing::TempDir;

struct Pem {
  std::string certificate;
  std::string key;
};

std::string BioText(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// A self-signed P-256 certificate for localhost / 127.0.0.1 that is its own
// CA, valid for an hour.
Pem SelfSigned(const std::string& common_name) {
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(EVP_EC_gen("P-256"), EVP_PKEY_free);
  EXPECT_NE(key, nullptr);
  std::unique_ptr<X509, decltype(&X509_free)> x(X509_new(), X509_free);
  X509_set_version(x.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(x.get()), 1);
  X509_gmtime_adj(X509_getm_notBefore(x.get()), -60);
  X509_gmtime_adj(X509_getm_notAfter(x.get()), 3600);
  X509_set_pubkey(x.get(), key.get());
  X509_NAME* name = X509_get_subject_name(x.get());
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>(common_name.c_str()), -1, -1,
                             0);
  X509_set_issuer_name(x.get(), name);
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, x.get(), x.get(), nullptr, nullptr, 0);
  for (auto [nid, value] : {std::pair{NID_subject_alt_name, "DNS:localhost,IP:127.0.0.1"},
                            std::pair{NID_basic_constraints, "critical,CA:TRUE"}}) {
    X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
    EXPECT_NE(ext, nullptr);
    X509_add_ext(x.get(), ext, -1);
    X509_EXTENSION_free(ext);
  }
  EXPECT_GT(X509_sign(x.get(), key.get(), EVP_sha256()), 0);
  Pem pem;
  std::unique_ptr<BIO, decltype(&BIO_free)> cert_bio(BIO_new(BIO_s_mem()), BIO_free);
  PEM_write_bio_X509(cert_bio.get(), x.get());
  pem.certificate = BioText(cert_bio.get());
  std::unique_ptr<BIO, decltype(&BIO_free)> key_bio(BIO_new(BIO_s_mem()), BIO_free);
  PEM_write_bio_PrivateKey(key_bio.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr);
  pem.key = BioText(key_bio.get());
  return pem;
}

std::string Write(const TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = (dir.path() / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Pem pem = SelfSigned("roomcatd");
    cert_ = Write(dir_, "server.pem", pem.certificate);
    key_ = Write(dir_, "server.key", pem.key);
    other_ca_ = Write(dir_, "other.pem", SelfSigned("someone else").certificate);
  }

  v1::ServerOptions Options() const {
    auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n");
    EXPECT_TRUE(o.ok());
    o->set_database_path((dir_ / "roomcat.db").string());
    o->mutable_tls()->set_cert_path(cert_);
    o->mutable_tls()->set_key_path(key_);
    return *o;
  }

  TempDir dir_;
  std::string cert_, key_, other_ca_;
};

TEST_F(TlsTest, AClientTrustingTheCertificateGetsAnswers) {
  auto server = RoomcatServer::Start(Options());
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  // By IP (the certificate's IP SAN): a bare machine may resolve no
  // "localhost" through gRPC's resolver.
  auto client = client::RoomcatClient::Connect(
      {.address = "127.0.0.1:" + std::to_string((*server)->port()),
       .deadline_s = 10,
       .tls_ca_path = cert_});
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  auto health = (*client)->Health();
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->server, HealthCheckResponse::SERVING);
  EXPECT_TRUE((*client)->ListDictionaries().ok());
}

TEST_F(TlsTest, PlaintextAndUntrustedClientsAreRefused) {
  auto server = RoomcatServer::Start(Options());
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  const std::string address = "127.0.0.1:" + std::to_string((*server)->port());
  auto trusted =
      client::RoomcatClient::Connect({.address = address, .deadline_s = 10, .tls_ca_path = cert_});
  ASSERT_TRUE(trusted.ok());
  ASSERT_TRUE((*trusted)->ListDictionaries().ok()) << "the server must be reachable at all";
  auto plaintext = client::RoomcatClient::Connect({.address = address, .deadline_s = 3});
  ASSERT_TRUE(plaintext.ok());
  EXPECT_EQ((*plaintext)->ListDictionaries().status().code(), StatusCode::kUnavailable);
  auto untrusted = client::RoomcatClient::Connect(
      {.address = address, .deadline_s = 3, .tls_ca_path = other_ca_});
  ASSERT_TRUE(untrusted.ok());
  EXPECT_EQ((*untrusted)->ListDictionaries().status().code(), StatusCode::kUnavailable);
}

TEST_F(TlsTest, AMissingKeyOrCertificateStopsTheServerWithTheField) {
  v1::ServerOptions no_key = Options();
  no_key.mutable_tls()->set_key_path((dir_ / "missing.key").string());
  auto a = RoomcatServer::Start(no_key);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("tls.key_path"), std::string::npos) << a.status().ToString();
  v1::ServerOptions bad_cert = Options();
  bad_cert.mutable_tls()->set_cert_path(Write(dir_, "garbage.pem", "not a certificate"));
  EXPECT_FALSE(RoomcatServer::Start(bad_cert).ok());
}

}  // namespace
}  // namespace roomcat::server
