# standd and standctl: owned by the daemon issue.
