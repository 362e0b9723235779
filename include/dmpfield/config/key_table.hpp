/// @file
/// One declaration of the keys of a configuration section: each key's name with the function that
/// reads its value into the section's settings. The allowed-key check and the parsing both come
/// from that one list, so a key cannot be parsed and rejected at once (or accepted and ignored).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"

namespace dmpfield {

template <class Settings>
struct KeyReader {
  const char* name;
  // Reads the key's value (present in the file) into settings; ConfigError on a bad value.
  void (*read)(const ConfigNode& value, Settings& settings);
};

// The names of the keys, in their order.
template <class Settings, std::size_t N>
std::vector<std::string> key_names(const KeyReader<Settings> (&keys)[N]) {
  std::vector<std::string> names;
  for (const KeyReader<Settings>& key : keys) names.emplace_back(key.name);
  return names;
}

// Rejects a key of section that is not in keys (and a key given twice), then reads every key that
// is present, in the order of keys; absent keys keep the value settings already has. A null or
// absent section reads nothing.
template <class Settings, std::size_t N>
void read_keys(const ConfigNode& section, const KeyReader<Settings> (&keys)[N],
               Settings& settings) {
  if (!section.defined()) return;
  section.reject_unknown_keys(key_names(keys));
  for (const KeyReader<Settings>& key : keys) {
    if (section.has(key.name)) key.read(section[key.name], settings);
  }
}

}  // namespace dmpfield
