#include "server/storage/record_writer.hpp"

#include <sqlite3.h>

#include <variant>

#include "server/storage/provenance_row.hpp"
#include "server/storage/record_columns.hpp"
#include "server/storage/stream_catalog_tables.hpp"

namespace leadtime::storage {

struct RecordWriter::Statements {
  explicit Statements(Database& db)
      : command(db, catalog::commands),
        odometry(db, catalog::odometry),
        input(db, catalog::operator_inputs),
        event(db, catalog::events),
        localization(db, catalog::localizations),
        ground_truth(db, catalog::ground_truth),
        time_exchange(db, catalog::time_exchanges),
        haptic_sample(db, catalog::haptic_samples),
        arm_command(db, catalog::arm_commands),
        arm_target(db, catalog::arm_targets),
        arm_state(db, catalog::arm_states),
        ball_estimate(db, catalog::ball_estimates),
        provenance(db) {}

  void write(const CommandRecord& r) { command.write(r); }
  void write(const OdometryRecord& r) { odometry.write(r); }
  void write(const InputRecord& r) { input.write(r); }
  void write(const EventRecord& r) { event.write(r); }
  void write(const PoseRecord& r) {
    if (r.kind == PoseRecord::Kind::localization) {
      localization.write(r);
    } else {
      ground_truth.write(r);
    }
  }
  void write(const TimeExchangeRecord& r) { time_exchange.write(r); }
  void write(const HapticSampleRecord& r) { haptic_sample.write(r); }
  void write(const ArmCommandRecord& r) { arm_command.write(r); }
  void write(const ArmTargetRecord& r) { arm_target.write(r); }
  void write(const ArmStateRecord& r) { arm_state.write(r); }
  void write(const BallEstimateRecord& r) { ball_estimate.write(r); }
  void write(const ProvenanceRecord& r) { provenance.write(r); }

  RecordStatement<catalog::commands_columns> command;
  RecordStatement<catalog::odometry_columns> odometry;
  RecordStatement<catalog::operator_inputs_columns> input;
  RecordStatement<catalog::events_columns> event;
  RecordStatement<catalog::localizations_columns> localization;
  RecordStatement<catalog::ground_truth_columns> ground_truth;
  RecordStatement<catalog::time_exchanges_columns> time_exchange;
  RecordStatement<catalog::haptic_samples_columns> haptic_sample;
  RecordStatement<catalog::arm_commands_columns> arm_command;
  RecordStatement<catalog::arm_targets_columns> arm_target;
  RecordStatement<catalog::arm_states_columns> arm_state;
  RecordStatement<catalog::ball_estimates_columns> ball_estimate;
  ProvenanceWriter provenance;
};

RecordWriter::RecordWriter(Database& db) : db_(db), statements_(std::make_unique<Statements>(db)) {}

RecordWriter::~RecordWriter() = default;

void RecordWriter::write(const Record& r) {
  std::visit([&](const auto& record) { statements_->write(record); }, r);
}

void RecordWriter::reset() noexcept {
  for (sqlite3_stmt* s = sqlite3_next_stmt(db_.handle(), nullptr); s != nullptr;
       s = sqlite3_next_stmt(db_.handle(), s)) {
    sqlite3_reset(s);
    sqlite3_clear_bindings(s);
  }
}

}  // namespace leadtime::storage
