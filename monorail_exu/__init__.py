"""monorail-exu: vehicle dynamics of straddle-type monorails on Exudyn."""
__version__ = "0.1.0"
