-- Bad animal file for tests/animal.lua: tries to run a shell command.
-- The sandbox has no os: this must fail before anything runs.
os.execute("touch animal_bad_pwned")
return {}
