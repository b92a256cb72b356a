// The operator console's join links (/?session=N&token=T) of the live
// sessions this tab started or re-issued: the server tells their maker alone
// (docs/access.md), so the tab keeps them in its sessionStorage. Another
// experimenter tab reads it again (GET /api/sessions/{id}/join-link) or
// re-issues it (POST, the monitor's "new join link"), which revokes the old.
const JOIN_KEY = 'leadtime.joinUrls';
function joinUrls() {
  try {
    return JSON.parse(sessionStorage.getItem(JOIN_KEY) ?? '{}');
  } catch {
    return {};
  }
}

// session: {id, join_url}.
export function rememberJoinUrl(session) {
  if (!session || !Number.isInteger(session.id) || typeof session.join_url !== 'string') return;
  try {
    sessionStorage.setItem(JOIN_KEY, JSON.stringify({ ...joinUrls(), [session.id]: session.join_url }));
  } catch {
    // storage refused: the monitor offers a new join link
  }
}

// The operator console's join link of a live session, or null when this tab was not told it.
export function joinLink(sessionId) {
  return joinUrls()[sessionId] ?? null;
}

// An answer that made or re-issued a live session's link ({session_id,
// join_url}, as start and join-link give it): kept.
export function joinLinkFrom(answer) {
  if (answer && typeof answer.join_url === 'string') rememberJoinUrl({ id: answer.session_id, join_url: answer.join_url });
}
