# unit files (filled by the daemon work)
