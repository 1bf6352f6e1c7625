"""FSW process: axial-force models, plunge depth, filtering and identification (thesis chapter 4)."""
