// check_credentials (security.h): the checks a process makes of its credential set before its
// participant, in the process with libcrypto, the library Fast DDS's own checks use. They ran
// as five openssl commands per process before: 0.06 s of CPU and 0.4 s of wall time each on a
// loaded 2-core machine, times 257 processes at the start of a 256-agent run
// (docs/performance.md, "Secure cost"). Making a set stays with the openssl command line.
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "sextant/base/error.h"
#include "sextant/dds/security.h"

namespace sextant::dds::security {

namespace {

namespace fs = std::filesystem;

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

/// libcrypto's reason for the last failure (its error queue, emptied), or `otherwise`.
std::string last_error(const std::string& otherwise) {
  std::string reason;
  while (const unsigned long code = ERR_get_error()) {
    if (const char* text = ERR_reason_error_string(code)) reason = text;
  }
  return reason.empty() ? otherwise : reason;
}

Bio open(const std::string& path) {
  ERR_clear_error();
  Bio bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) throw InputError("security: cannot read " + path);
  return bio;
}

Cert read_certificate(const std::string& path) {
  Cert cert(PEM_read_bio_X509(open(path).get(), nullptr, nullptr, nullptr));
  if (!cert) {
    throw InputError("security: " + path + ": not a PEM certificate: " + last_error("unreadable"));
  }
  return cert;
}

/// A store holding the set's CA: what every certificate and signature must chain to.
Store ca_store(const std::string& ca_path) {
  Store store(X509_STORE_new());
  const Cert ca = read_certificate(ca_path);
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) {
    throw InputError("security: " + ca_path + ": not usable as a CA: " + last_error("unknown"));
  }
  return store;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void require_file(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw InputError("security: " + path +
                     " does not exist (make the set with `sextant "
                     "security init DIR`)");
  }
}

}  // namespace

void check_credentials(const std::string& dir, const std::string& identity) {
  const CredentialFiles files(dir);
  if (!fs::is_directory(dir)) {
    throw InputError("security: credential directory " + dir + " does not exist");
  }
  const std::string cert_path = files.identity_cert(identity);
  const std::string key_path = files.identity_key(identity);
  const std::string permissions = files.permissions(identity);
  for (const std::string& path :
       {files.ca_cert(), files.governance(), permissions, cert_path, key_path}) {
    require_file(path);
  }
  const Store store = ca_store(files.ca_cert());

  // The identity's certificate chains to the CA and is valid now (as `openssl verify`).
  const Cert cert = read_certificate(cert_path);
  StoreContext context(X509_STORE_CTX_new());
  if (!context || X509_STORE_CTX_init(context.get(), store.get(), cert.get(), nullptr) != 1) {
    throw std::runtime_error("security: libcrypto cannot verify " + cert_path);
  }
  if (X509_verify_cert(context.get()) != 1) {
    throw InputError("security: " + cert_path + ": not a valid certificate of the CA " +
                     files.ca_cert() + ": " +
                     X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get())));
  }

  // Its key is the certificate's.
  const Key key(PEM_read_bio_PrivateKey(open(key_path).get(), nullptr, nullptr, nullptr));
  if (!key) {
    throw InputError("security: " + key_path + ": not a private key: " + last_error("unreadable"));
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw InputError("security: " + key_path + ": not the private key of " + cert_path);
  }

  // Governance and permissions carry a valid S/MIME signature of the CA (as `openssl smime
  // -verify -CAfile ca.pem`; Fast DDS checks the same before it reads them).
  for (const std::string& document : {files.governance(), permissions}) {
    BIO* content = nullptr;
    const Pkcs7 signature(SMIME_read_PKCS7(open(document).get(), &content));
    const Bio content_owner(content);
    const bool valid = signature && PKCS7_verify(signature.get(), nullptr, store.get(), content,
                                                 nullptr, PKCS7_TEXT) == 1;
    if (!valid) {
      throw InputError("security: " + document + ": not signed by the CA " + files.ca_cert() +
                       ": " + last_error("no valid signature"));
    }
  }

  // Its permissions name it: Fast DDS looks its grant up by the certificate's subject
  // (Permissions.cpp, check_subject_name) and makes no participant otherwise.
  const std::string subject = rfc2253_subject_of(identity);
  if (read_text(permissions).find("<subject_name>" + subject + "</subject_name>") ==
      std::string::npos) {
    throw InputError("security: " + permissions + ": grants nothing to the identity " + identity +
                     " (no subject_name " + subject + ")");
  }
}

namespace {

std::string prefix_of_name(const X509_NAME* name, const std::string& what) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (X509_NAME_digest(name, EVP_sha256(), md, &length) != 1 || length < 6) {
    throw InputError("security: cannot hash the subject of " + what);
  }
  // PKIDH.cpp adjust_participant_key, bytes 0-5 of the GUID prefix.
  std::string prefix(6, '\0');
  prefix[0] = static_cast<char>(0x80 | (md[0] >> 1));
  for (int i = 1; i < 6; ++i) {
    prefix[i] = static_cast<char>(((md[i - 1] << 7) & 0xff) | (md[i] >> 1));
  }
  return prefix;
}

}  // namespace

std::string handshake_prefix(const std::string& subject) {
  using Name = std::unique_ptr<X509_NAME, Deleter<X509_NAME, X509_NAME_free>>;
  Name name(X509_NAME_new());
  if (!name) throw InputError("security: out of memory for the subject " + subject);
  // "/A=v/B=w" as openssl -subj reads it (UTF-8 strings, its default string mask).
  std::size_t at = 0;
  while (at < subject.size()) {
    if (subject[at] != '/')
      throw InputError("security: subject " + subject + ": no '/' at " + std::to_string(at));
    const std::size_t end = std::min(subject.find('/', at + 1), subject.size());
    const std::string field = subject.substr(at + 1, end - at - 1);
    const std::size_t equals = field.find('=');
    if (equals == std::string::npos ||
        X509_NAME_add_entry_by_txt(
            name.get(), field.substr(0, equals).c_str(), MBSTRING_UTF8,
            reinterpret_cast<const unsigned char*>(field.c_str()) + equals + 1, -1, -1, 0) != 1) {
      throw InputError("security: subject " + subject + ": cannot read '" + field + "'");
    }
    at = end;
  }
  return prefix_of_name(name.get(), subject);
}

std::string handshake_prefix_of_certificate(const std::string& path) {
  const Cert cert = read_certificate(path);
  return prefix_of_name(X509_get_subject_name(cert.get()), path);
}

}  // namespace sextant::dds::security
