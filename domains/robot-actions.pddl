; robot-actions: push and lift objects of a pile, with support preconditions.
; After Paus (KIT 2022), Listing 1 (section 5.1.2), made valid typed PDDL,
; with effects for push, and with the bimanual strategy of section 5.1.2 as
; actions of their own (push-secured, lift-secured), so that the symbolic
; planner itself chooses between one and two hands.
; Predicates and the choices made here are described in domains/README.md.
(define (domain robot-actions)
  (:requirements :strips :typing :negative-preconditions :equality
                :disjunctive-preconditions :universal-preconditions :conditional-effects)

  ; The same types as push-planning.pddl. Hands are entities because a hand
  ; can support an object (after lifting it, or while securing it).
  (:types
    entity side - object
    hand item - entity
    movable - item)

  (:predicates
    ; ?s supports ?o: removing ?s would make ?o move. Both directions may
    ; hold: (supp ?b ?a) and (supp ?a ?b) is support of ?b from above by ?a
    ; (top-down support, found by support polygon analysis).
    (supp ?s - entity ?o - item)
    ; the hand holds nothing and secures nothing.
    (hand-free ?h - hand)
    ; ?m has been pushed (it moved on its supporter; the support graph is unchanged).
    (pushed ?m - movable)
    ; ?m has been lifted off its supporter (and is held by a hand until handed over).
    (lifted ?m - movable))

  ; Push object ?a on object ?b using hand ?h (Listing 1). Safe with one hand
  ; only when ?a does not support ?b from above.
  (:action push
    :parameters (?a - movable ?b - item ?h - hand)
    :precondition (and (hand-free ?h)
                       (supp ?b ?a)
                       (not (supp ?a ?b)))
    :effect (pushed ?a))

  ; Lift object ?a from object ?b using hand ?h (Listing 1), when nothing rests on
  ; ?a: Listing 1 only asks (not (supp ?a ?b)), so the bottom of a stack could be
  ; lifted with its load (section 5.1.2 counts a changed support relation of another
  ; object as an undesired effect). The loads are taken first. Lifted, ?a rests on
  ; nothing: Listing 1 deletes only (supp ?b ?a), which left a board lifted off one of
  ; two blocks still "supported" by the other.
  (:action lift
    :parameters (?a - movable ?b - item ?h - hand)
    :precondition (and (hand-free ?h)
                       (supp ?b ?a)
                       (not (supp ?a ?b))
                       (forall (?o - item) (not (supp ?a ?o))))
    :effect (and (not (supp ?b ?a))
                 (forall (?s - item) (not (supp ?s ?a)))
                 (supp ?h ?a)
                 (not (hand-free ?h))
                 (lifted ?a)))

  ; Bimanual push (section 5.1.2, Algorithm 5): ?a supports ?b from above,
  ; so the second hand ?hs secures ?b while ?h pushes ?a. Afterwards ?b rests
  ; on the securing hand (the worst case, SUPP(H_S, S)) and ?a no longer
  ; supports it.
  (:action push-secured
    :parameters (?a - movable ?b - item ?h - hand ?hs - hand)
    :precondition (and (not (= ?h ?hs))
                       (hand-free ?h)
                       (hand-free ?hs)
                       (supp ?b ?a)
                       (supp ?a ?b))
    :effect (and (pushed ?a)
                 (not (supp ?a ?b))
                 (supp ?hs ?b)
                 (not (hand-free ?hs))))

  ; Bimanual lift (section 5.1.2, Algorithm 5): ?a supports ?b from above,
  ; so the second hand ?hs secures ?b while ?h lifts ?a off ?b. Nothing but ?b may
  ; rest on ?a (as for lift).
  (:action lift-secured
    :parameters (?a - movable ?b - item ?h - hand ?hs - hand)
    :precondition (and (not (= ?h ?hs))
                       (hand-free ?h)
                       (hand-free ?hs)
                       (supp ?b ?a)
                       (supp ?a ?b)
                       (forall (?o - item) (or (= ?o ?b) (not (supp ?a ?o)))))
    :effect (and (not (supp ?b ?a))
                 (forall (?s - item) (not (supp ?s ?a)))
                 (not (supp ?a ?b))
                 (supp ?h ?a)
                 (supp ?hs ?b)
                 (not (hand-free ?h))
                 (not (hand-free ?hs))
                 (lifted ?a)))

  ; Hand the object ?a that hand ?h holds over (to a person: it leaves the scene), so
  ; that ?h is free again. Not in Listing 1: without it a hand that lifted a load stays
  ; busy, and an object under a load is out of reach when only the other arm could take
  ; the load.
  (:action hand-over
    :parameters (?a - movable ?h - hand)
    :precondition (and (lifted ?a)
                       (supp ?h ?a))
    :effect (and (not (supp ?h ?a))
                 (hand-free ?h))))
