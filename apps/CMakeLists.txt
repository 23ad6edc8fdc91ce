# command-line programs built on the engine alone
