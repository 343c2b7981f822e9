"""Studies and demos of both robots, composed over the library.

A study (control, design, workspace map, estimation against a physics engine) composes public
functions of :mod:`stridyn.wright`, :mod:`stridyn.strider`, :mod:`stridyn.stance` and
:mod:`stridyn.symbolic`, sweeps them with :mod:`stridyn.sweep` and writes figures and tables; it adds
no physics. This package sits above the library: the library never imports it, and the CLI is a thin
layer over it.
"""
