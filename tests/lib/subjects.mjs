// A subject's registration as a study whose protocol is not anonymous takes
// it (server/experiments/consent.hpp, docs/experimenter.md): the identity,
// a consent date that is a real date and not in the future, age and sex.
// `extra` adds answers or overrides these; its identity fields join these.

export const CONSENT_DATE = '2026-12-01';

export function consentedSubject(code, extra = {}) {
  const { identity, ...answers } = extra;
  return {
    code,
    age: 30,
    sex: 'undisclosed',
    ...answers,
    identity: { full_name: `Subject ${code}`, consent_given_at: CONSENT_DATE, ...(identity ?? {}) },
  };
}

// The UTC date `days` from now as YYYY-MM-DD (the server's consent dates are checked against its UTC date).
export function utcDate(days = 0) {
  return new Date(Date.now() + days * 86400000).toISOString().slice(0, 10);
}
