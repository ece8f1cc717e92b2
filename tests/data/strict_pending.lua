-- The stored gaits that do not pass the strict acceptance yet
-- (gait.acceptance, doc/measures.md), by animal and gait, with the checks
-- they fail (scripts/acceptance.lua, doc/research-log.md 2026-12-20).
-- tests/gaits.lua skips them with that reason; a gait searched again under
-- the strict rules leaves this list, and then its test runs.
return {}
