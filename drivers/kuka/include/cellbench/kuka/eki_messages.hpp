#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "cellbench/kuka/kuka_pose.hpp"

namespace cellbench::kuka {

/// EKI configuration name on the controller (file CellbenchEki.xml in
/// C:/KRC/ROBOTER/Config/User/Common/EthernetKRL), default robot-side port, and the record names
/// exchanged. Mirrored by drivers/kuka/krc/ and checked by tests/drivers/kuka/krc_files_test.cpp.
struct EkiProtocol {
  static constexpr const char* kConfigName = "CellbenchEki";
  static constexpr std::uint16_t kDefaultPort = 54600;
  static constexpr const char* kMoveRecord = "CbMove";
  static constexpr const char* kStopRecord = "CbStop";
  static constexpr const char* kStateRecord = "CbState";
  static constexpr int kTypePtp = 1;
  static constexpr int kTypeLin = 2;
};

enum class MotionType { kPtp, kLin };

/// A motion command. PTP: velocity/acceleration in % of axis maximum ($VEL_AXIS/$ACC_AXIS);
/// LIN: mm/s and mm/s^2 (the KRL program converts to $VEL.CP/$ACC.CP in m/s, m/s^2).
struct MoveCommand {
  MotionType type = MotionType::kPtp;
  KukaPose target;  ///< TCP in BASE_DATA[base], TOOL_DATA[tool]
  double velocity = 10.0;
  double acceleration = 50.0;
  double blend_mm = 0.0;  ///< C_DIS approximation distance, 0 = exact stop
  int tool = 1;
  int base = 0;
};

/// What the controller reports about a command.
enum class EkiEvent { kAccepted, kStarted, kReached, kError };

/// `<CbState Id=".." Event="accepted|started|reached|error" Text=".." X=".." ... A6=".."/>`
struct EkiStateMessage {
  std::uint32_t id = 0;
  EkiEvent event = EkiEvent::kAccepted;
  std::string text;
  KukaPose pose;     ///< $POS_ACT when sent
  JointsDeg axes{};  ///< $AXIS_ACT when sent
};

/// Writes `<CbMove Id=".." Type="1|2" X=".." Y=".." Z=".." A=".." B=".." C=".." Vel=".."
/// Acc=".." Blend=".." Tool=".." Base=".."/>` (locale-independent numbers).
std::string write_move(std::uint32_t id, const MoveCommand& cmd);
/// Writes `<CbStop Id=".."/>`.
std::string write_stop(std::uint32_t id);
/// Writes a state record (used by the simulated KRC and tests).
std::string write_state(const EkiStateMessage& msg);
/// Parses a CbState record; nullopt (with `error` set) if it is not one.
std::optional<EkiStateMessage> parse_state(const std::string& record, std::string* error);
const char* to_string(EkiEvent e);

}  // namespace cellbench::kuka
