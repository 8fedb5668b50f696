"""The command lines that use several of lls_sim's subpackages (the standalone runs, the sweeps).

They sit above the subpackages they call, so that no subpackage imports
another one back for its command line.
"""
