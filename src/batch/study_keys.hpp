#pragma once
// The batch study file's keys: one table that the study reader is held to (its KeyRegistry: a
// reader asking for an undocumented key, or checking a number against another range, fails as a
// bug) and that the generated reference prints beside the formulation's (`heliodrone
// reference`, docs/reference.md).

#include <span>
#include <string>
#include <string_view>

#include "../core/toml_reader.hpp"
#include "../formulation/reference.hpp"

namespace heliodrone::batch {

std::span<const KeyDoc> study_keys();
// The entry documenting a (normalised: "study.parameters[].key") path, or nullptr.
const KeyDoc* find_study_key_doc(std::string_view path);
KeyRegistry study_key_registry();
// The study section of the reference, as Markdown.
std::string study_reference_markdown();
// What `heliodrone reference` prints: the formulation reference, then the study's.
std::string reference_markdown();

}  // namespace heliodrone::batch
