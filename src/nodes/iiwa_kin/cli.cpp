// SPDX-License-Identifier: BSD-3-Clause
#include "cli.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/command_line.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/kinematics/kinematics.hpp"

namespace dmpfield::iiwa_kin {
namespace {

constexpr const char* kUsage =
    "usage: iiwa-kin fk --q q1,...,qN [--frame NAME] [--urdf PATH] [--json]\n"
    "       iiwa-kin ik --position x,y,z --orientation w,x,y,z [--seed q1,...,qN]"
    " [--frame NAME] [--urdf PATH] [--json]\n";

// The subcommand (fk or ik) and its flags, on the shared parser (common/command_line.hpp).
struct Invocation {
  std::string command;
  nodes::CommandLine flags;
  bool json() const { return flags.has("--json"); }
};

Invocation parse_command_line(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("command: missing; expected fk or ik");
  const std::string& command = args[0];
  std::vector<std::string> options;
  if (command == "fk") {
    options = {"--q", "--frame", "--urdf"};
  } else if (command == "ik") {
    options = {"--position", "--orientation", "--seed", "--frame", "--urdf"};
  } else {
    throw UsageError("command: '" + command + "'; expected fk or ik");
  }
  // CommandLine reads argv[1..]: args[0], the command, stands in for the program name.
  std::vector<const char*> argv;
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  try {
    return {command,
            nodes::CommandLine(static_cast<int>(argv.size()), argv.data(), options, {"--json"})};
  } catch (const std::invalid_argument& error) {
    throw UsageError(error.what());
  }
}

std::string required(const Invocation& line, const std::string& flag, const std::string& expected) {
  if (!line.flags.has(flag)) throw UsageError(flag + ": missing; expected " + expected);
  return line.flags.text(flag, "");
}

std::string value_or(const Invocation& line, const std::string& flag, const std::string& fallback) {
  return line.flags.text(flag, fallback);
}

// nodes::parse_numbers, its errors as usage errors.
std::vector<double> parse_numbers(const std::string& flag, const std::string& value, int count) {
  try {
    return nodes::parse_numbers(flag, value, count);
  } catch (const std::invalid_argument& error) {
    throw UsageError(error.what());
  }
}

int frame_of(const SerialChain& chain, const std::string& name) {
  const int frame = chain.frame_index(name);
  if (frame < 0) {
    std::string names;
    for (const std::string& frame_name : chain.frame_names()) names += " " + frame_name;
    throw UsageError("--frame: '" + name + "'; expected a link of the chain:" + names);
  }
  return frame;
}

std::string joint_count(const SerialChain& chain) {
  return std::to_string(chain.num_joints()) + " comma-separated joint positions (rad)";
}

void print_numbers(std::ostream& out, const double* values, int count) {
  char buffer[32];
  out << "[";
  for (int i = 0; i < count; ++i) {
    std::snprintf(buffer, sizeof(buffer), "%.12g", values[i]);
    out << (i ? ", " : "") << buffer;
  }
  out << "]";
}

Eigen::Vector4d wxyz(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond quaternion(R);
  if (quaternion.w() < 0.0) quaternion.coeffs() *= -1.0;
  return Eigen::Vector4d(quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z());
}

int run_fk(const Invocation& line, const SerialChain& chain, std::ostream& out) {
  const std::vector<double> values =
      parse_numbers("--q", required(line, "--q", joint_count(chain)), chain.num_joints());
  const int frame = frame_of(chain, value_or(line, "--frame", "iiwa_link_ee"));
  const Eigen::Map<const Eigen::VectorXd> q(values.data(), chain.num_joints());

  ChainData data(chain);
  forward_kinematics(chain, data, q);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, chain.num_joints());
  frame_jacobian(chain, data, frame, Eigen::Vector3d::Zero(), J);
  const Eigen::Isometry3d& X_WF = frame_pose(data, frame);
  const Eigen::Vector3d p_WF = X_WF.translation();
  const Eigen::Vector4d quaternion = wxyz(X_WF.linear());
  const Eigen::Matrix<double, Eigen::Dynamic, 6> J_row_major = J.transpose();

  if (line.json()) {
    out << "{\"position\": ";
    print_numbers(out, p_WF.data(), 3);
    out << ", \"orientation_wxyz\": ";
    print_numbers(out, quaternion.data(), 4);
    out << ", \"jacobian\": [";
    for (int row = 0; row < 6; ++row) {
      out << (row ? ", " : "");
      print_numbers(out, J_row_major.col(row).data(), chain.num_joints());
    }
    out << "]}\n";
  } else {
    out << "frame " << chain.frame_name(frame) << "\nposition (m): ";
    print_numbers(out, p_WF.data(), 3);
    out << "\norientation [w, x, y, z]: ";
    print_numbers(out, quaternion.data(), 4);
    out << "\njacobian (world frame, rows vx vy vz wx wy wz):\n";
    for (int row = 0; row < 6; ++row) {
      out << "  ";
      print_numbers(out, J_row_major.col(row).data(), chain.num_joints());
      out << "\n";
    }
  }
  return kExitOk;
}

int run_ik(const Invocation& line, const SerialChain& chain, std::ostream& out) {
  const std::vector<double> position =
      parse_numbers("--position", required(line, "--position", "x,y,z (m)"), 3);
  const std::vector<double> orientation =
      parse_numbers("--orientation", required(line, "--orientation", "w,x,y,z"), 4);
  Eigen::Quaterniond quaternion(orientation[0], orientation[1], orientation[2], orientation[3]);
  if (!(quaternion.norm() > 1e-9)) {
    throw UsageError("--orientation: '" + line.flags.text("--orientation", "") +
                     "'; expected a non-zero quaternion w,x,y,z");
  }
  Eigen::VectorXd q = Eigen::VectorXd::Zero(chain.num_joints());
  if (line.flags.has("--seed")) {
    const std::vector<double> seed =
        parse_numbers("--seed", line.flags.text("--seed", ""), chain.num_joints());
    q = Eigen::Map<const Eigen::VectorXd>(seed.data(), chain.num_joints());
  }
  const int frame = frame_of(chain, value_or(line, "--frame", "iiwa_link_ee"));

  Eigen::Isometry3d X_W_target = Eigen::Isometry3d::Identity();
  X_W_target.translation() = Eigen::Vector3d(position[0], position[1], position[2]);
  X_W_target.linear() = quaternion.normalized().toRotationMatrix();
  ChainData data(chain);
  const IkResult result =
      inverse_kinematics(chain, data, frame, Eigen::Vector3d::Zero(), X_W_target, IkOptions{}, q);

  char errors[96];
  std::snprintf(errors, sizeof(errors), "%.3g, \"orientation_error\": %.3g", result.position_error,
                result.orientation_error);
  if (line.json()) {
    out << "{\"q\": ";
    print_numbers(out, q.data(), chain.num_joints());
    out << ", \"position_error\": " << errors
        << ", \"converged\": " << (result.converged ? "true" : "false")
        << ", \"within_limits\": " << (result.within_limits ? "true" : "false") << "}\n";
  } else {
    out << "q (rad): ";
    print_numbers(out, q.data(), chain.num_joints());
    out << "\nposition error (m): " << result.position_error
        << "\norientation error (rad): " << result.orientation_error
        << "\nconverged: " << (result.converged ? "yes" : "no") << " after " << result.iterations
        << " iterations"
        << "\nwithin limits: " << (result.within_limits ? "yes" : "no") << "\n";
  }
  return result.converged ? kExitOk : kExitFailure;
}

}  // namespace

std::string default_urdf_path() { return data_dir() + "/robots/iiwa14.urdf"; }

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    out << kUsage;
    return kExitOk;
  }
  try {
    const Invocation line = parse_command_line(args);
    const SerialChain chain = SerialChain::from_urdf_file(
        value_or(line, "--urdf", default_urdf_path()), "iiwa_link_0", "iiwa_link_ee");
    return line.command == "fk" ? run_fk(line, chain, out) : run_ik(line, chain, out);
  } catch (const UsageError& error) {
    err << nodes::usage_error_line("iiwa-kin", error.what(), kUsage) << "\n";
    return kExitUsage;
  } catch (const std::exception& error) {
    err << "iiwa-kin: " << error.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace dmpfield::iiwa_kin
