-- Bad animal file for tests/animal.lua: tries to compile code at run time.
return load("return {}")()
