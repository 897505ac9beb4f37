#pragma once
// Where a batch record came from: the SHA-256 of every file its answer
// depends on (study, case list, formulation, catalogue), with the solver and its options, so a
// record read later says exactly what produced it and a resumed or merged batch can refuse a
// ledger written from other inputs. SHA-256 by OpenSSL's libcrypto.

#include <string>
#include <string_view>

#include "../core/expected.hpp"

namespace heliodrone::batch {

// Lower-case hex SHA-256 of a text.
std::string sha256_hex(std::string_view data);
// Of a file's bytes; kIo when it cannot be read.
Expected<std::string> sha256_file(const std::string& path);
// Of a folder's *.csv files (the catalogue): each file's name, size and bytes, in name order.
Expected<std::string> sha256_csv_folder(const std::string& dir);

}  // namespace heliodrone::batch
