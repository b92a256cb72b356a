// Which form field a server refusal names. The API's 400 bodies say
// "field 'age' must be …", a nested one "stereo: field 'mode' must be …",
// an unknown one "unknown field 'x'": the answer is "age", "stereo.mode", "x".
const FIELD = /^(?:([a-z_]+): )?(?:unknown )?field '([^']+)'/;

export function fieldOf(message) {
  const m = FIELD.exec(message ?? '');
  if (!m) return null;
  return m[1] ? `${m[1]}.${m[2]}` : m[2];
}
