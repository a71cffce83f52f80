"""The ``ikcompare`` command line: one module per command, registered in :mod:`main`.

Kept empty on purpose: the executable's entry (:mod:`entry`) imports nothing heavy
before it can handle a Ctrl-C.
"""
