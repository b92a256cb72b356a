-- Why a study session is in its state when the server, not the experimenter,
-- moved it there: paused because its teleoperation session ended, because
-- the server stopped while it ran, or because a write to the database failed
-- (server/experiments/schedule_repository.hpp). Empty after the
-- experimenter's own moves. A trial's reason stays in its outcome
-- ({"aborted": "…"}).
ALTER TABLE study_sessions ADD COLUMN state_reason TEXT;

-- Every listing of trials asks whether each one was run again (redo_of).
CREATE INDEX trials_by_redo_of ON trials(redo_of);
