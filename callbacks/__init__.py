"""SB3 callbacks for hgg runs; each fills one hook and composes with ``CallbackList``."""
