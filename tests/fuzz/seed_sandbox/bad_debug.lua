-- Bad animal file for tests/animal.lua: no debug library in the sandbox
-- (it could remove the instruction limit).
debug.sethook()
return {}
