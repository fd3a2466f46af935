"""Controllers: one interface (:class:`~baornn_cli.controllers.base.Controller`), one file each."""
