// Whether the throw's device vouched for it (issue 24 row 11, SPEC §13): "signed" when the
// server checked its HMAC, "unverified" otherwise (the thesis device, a file, old firmware, a
// key the server does not hold). An unverified throw counts in bests, trends and the board only
// when a coach included it; the badge says which. Simulated throws have their own badge.
export interface MaybeVerified {
  simulated?: boolean | null;
  verification?: string | null;
  include_unverified?: boolean | null;
}

const REASONS: Record<string, string> = {
  unsigned: "its device did not sign it (the thesis device, a file, or firmware without a key)",
  unknown_key: "it is signed with a key this server does not hold for that device",
  before_signing: "it was stored before captures were signed",
};

export function isVerified(t: MaybeVerified): boolean {
  return t.verification === "verified";
}

/** The badge's HTML; "" for a simulated throw (its own badge) or one without the field. */
export function verificationBadge(t: MaybeVerified): string {
  if (t.simulated === true || t.verification === undefined || t.verification === null) return "";
  if (isVerified(t)) {
    return `<span class="badge verified" data-role="verification" data-value="verified" title="signed by its device: the server checked the signature">signed</span>`;
  }
  const counted = t.include_unverified === true;
  const why = REASONS[t.verification] ?? "the server could not check a signature";
  const title = `unverified: ${why}. ${counted ? "Counted in bests and the board: a coach included it." : "Left out of bests, trends and the board until a coach includes it."}`;
  return `<span class="badge unverified" data-role="verification" data-value="${t.verification}" data-counted="${counted}" title="${title}">unverified${counted ? "" : " · not counted"}</span>`;
}

/** The coach's switch on the throw page: count an unverified throw or leave it out. */
export function includeToggleHtml(t: MaybeVerified): string {
  if (t.simulated === true || t.verification === undefined || isVerified(t)) return "";
  const counted = t.include_unverified === true;
  return `<button type="button" class="secondary" data-role="include-unverified" data-include="${!counted}">${counted ? "Leave this unverified throw out of bests and the board" : "Count this unverified throw in bests and the board"}</button>`;
}
