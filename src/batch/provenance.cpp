#include "batch/provenance.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include <fmt/format.h>

namespace heliodrone::batch {
namespace {

namespace fs = std::filesystem;

// One running digest (EVP, the OpenSSL 3 interface).
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw HeliodroneError(Error{ErrorCode::kInternal, "OpenSSL SHA-256 is unavailable", {}});
    }
  }
  void add(std::string_view data) { EVP_DigestUpdate(ctx_.get(), data.data(), data.size()); }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_.get(), md, &n);
    std::string out;
    for (unsigned int i = 0; i < n; ++i) out += fmt::format("{:02x}", md[i]);
    return out;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};

Expected<std::string> slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, "cannot read the file for its hash", SourcePos{path.string(), 0, 0, ""}};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string sha256_hex(std::string_view data) {
  Sha256 h;
  h.add(data);
  return h.hex();
}

Expected<std::string> sha256_file(const std::string& path) {
  auto text = slurp(path);
  if (!text) return text.error();
  return sha256_hex(*text);
}

Expected<std::string> sha256_csv_folder(const std::string& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".csv") files.push_back(e.path());
  }
  if (ec) return Error{ErrorCode::kIo, "cannot list the catalogue folder for its hash", SourcePos{dir, 0, 0, ""}};
  std::sort(files.begin(), files.end());
  Sha256 h;
  for (const auto& f : files) {
    auto text = slurp(f);
    if (!text) return text.error();
    h.add(fmt::format("{}\n{}\n", f.filename().string(), text->size()));
    h.add(*text);
  }
  return h.hex();
}

}  // namespace heliodrone::batch
