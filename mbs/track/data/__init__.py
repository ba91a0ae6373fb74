"""Published numbers of the study used by the track models (copied once; never read at run time
from anywhere else)."""
