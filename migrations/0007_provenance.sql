-- Provenance of every session (docs/protocols.md: any trial can be
-- analysed again): what ran it and how it was set up. One row per session,
-- written when the session is made and rewritten when the operator's input
-- device or the console's stereo mode changes; each state, the first
-- included, is also an `events` row of kind 'provenance' whose detail is
-- that state as JSON, so the history is kept.

CREATE TABLE session_provenance (
  session_id     INTEGER PRIMARY KEY REFERENCES sessions(id),
  server_version TEXT    NOT NULL,   -- leadtime-server's version
  config_sha256  TEXT    NOT NULL CHECK (length(config_sha256) = 64),  -- hex SHA-256 of the effective configuration as canonical JSON
  tau_v_ms       REAL    NOT NULL,   -- τv at the start [ms] (adaptive: where it starts)
  link           TEXT    NOT NULL,   -- JSON: agent, rates [Hz], timeouts [ms], τv policy, emulated links
  input_device   TEXT,               -- last seen: a console input's source, or the haptic bridge's device; NULL: none yet
  stereo_mode    TEXT    CHECK (stereo_mode IN ('mono', 'anaglyph', 'side-by-side', 'cross-eyed', 'top-bottom', 'xr')),
  recorded_at    TEXT    NOT NULL    -- ISO 8601 (server clock), when this state was taken
);
