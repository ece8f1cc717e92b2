-- Bad animal file for tests/animal.lua: tries to read a file.
local f = io.open("/etc/passwd")
return { name = f:read("l") }
