"""Control: the BAORNN objective and controller, the baselines, and the registry of controllers.

One interface (:class:`~baornn_cli.control.base.Controller`), one file per controller.
"""
