"""Engineering analyses on the multibody models: the virtual fastening test, the long rail section."""
