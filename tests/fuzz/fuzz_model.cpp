// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the model file loader (dmpfield/config/model_file.hpp). The input is the text of a
// model file. Property: every input either loads (and then saves and loads again to the same
// text) or ends in dmpfield::ConfigError; any other exception, a crash, a sanitizer report, a hang
// or an unbounded allocation is a finding.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "dmpfield/config/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dmpfield::DmpModel model = dmpfield::parse_model(text, "fuzz.json");
    const std::string saved = dmpfield::model_to_json(model);
    if (dmpfield::model_to_json(dmpfield::parse_model(saved, "saved.json")) != saved) std::abort();
  } catch (const dmpfield::ConfigError&) {
  }
  return 0;
}
