# systemd units: owned by the daemon issue.
