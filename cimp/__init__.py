"""cimp: contact-implicit trajectory optimization for legged robots."""
