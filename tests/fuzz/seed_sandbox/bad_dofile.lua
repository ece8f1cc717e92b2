-- Bad animal file for tests/animal.lua: tries to run another file.
return dofile("animals/goat.lua")
