// SPDX-License-Identifier: BSD-3-Clause
// Command lines of the nodes: "--name value" options and "--name" switches. Every error throws
// std::invalid_argument with a one-line message naming the flag, the value and what was expected;
// mains print it and exit with code 2.
#pragma once

#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace dmpfield::nodes {

class CommandLine {
 public:
  // argv[1..argc-1]; options take the next argument as their value, switches take none. Names
  // include the leading "--". Throws on an unknown flag, a flag given twice, an option without a
  // value and on positional arguments.
  CommandLine(int argc, const char* const* argv, const std::vector<std::string>& options,
              const std::vector<std::string>& switches);

  bool has(const std::string& flag) const;
  // The option's text, fallback when it is absent.
  std::string text(const std::string& flag, const std::string& fallback) const;
  // The option as a finite number in [min, max], fallback when it is absent.
  double number(const std::string& flag, double fallback, double min, double max) const;
  // The option as an integer in [min, max], fallback when it is absent.
  long long integer(const std::string& flag, long long fallback, long long min,
                    long long max) const;
  // The option as "x,y,z" (three finite numbers), fallback when it is absent.
  std::array<double, 3> vector3(const std::string& flag,
                                const std::array<double, 3>& fallback) const;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> switches_;
};

// Parses text as one finite number; throws naming flag and text when it is not.
double parse_number(const std::string& flag, const std::string& text);

// Parses "a,b,c,..." into exactly `count` finite numbers; throws naming flag, text and the
// entry that is not a number.
std::vector<double> parse_numbers(const std::string& flag, const std::string& text, int count);

// The one line a program prints on stderr for a bad command line, before it exits with code 2:
// "<program>: <error> (usage: <synopsis>; see --help)". The synopsis is usage's first line
// without "usage: ", with its continuation lines ("   [--flag X] ...") and its other forms
// ("   program other ...", joined by " | ").
std::string usage_error_line(const std::string& program, const std::string& error,
                             const std::string& usage);

// LCM's built-in URL, and the kernel receive buffer (bytes) the nodes ask for on udpm:// so that
// a burst of large messages (a full OBSTACLES table) is not dropped by the kernel. The kernel
// grants at most net.core.rmem_max (docs/security.md, "Receive buffers").
inline constexpr const char* kLcmDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";
inline constexpr int kLcmReceiveBuffer = 4194304;

// url with recv_buf_size=kLcmReceiveBuffer added when it is a udpm:// URL that sets none.
std::string with_receive_buffer(const std::string& url);

// The --lcm-url option, else $LCM_DEFAULT_URL, else kLcmDefaultUrl, through with_receive_buffer;
// the option must be a URL "provider://..." with provider one of udpm, memq, file, tcpq (throws
// otherwise).
std::string lcm_url(const CommandLine& command_line);

}  // namespace dmpfield::nodes
