# controller_service arrives with its issue.
