-- The teleoperation session each trial ran in. A study session interrupted
-- (its session ended, or the server restarted) resumes in another session,
-- so its trials' samples lie in more than one; the study session's own
-- session_id is only the latest. NULL for a trial not yet started, and for
-- trials started before this column existed (then the study session's
-- session is the best there is).

ALTER TABLE trials ADD COLUMN session_id INTEGER REFERENCES sessions(id);
UPDATE trials SET session_id = (
  SELECT ss.session_id FROM blocks b JOIN study_sessions ss ON ss.id = b.study_session_id WHERE b.id = trials.block_id)
WHERE started_at_ns IS NOT NULL;
