; push-planning: arrange table-top objects relative to each other by pushing.
; After Paus (KIT 2022), Listing 2 (section 5.2.1), made valid typed PDDL.
; Predicates and the choices made here are described in domains/README.md.
(define (domain push-planning)
  (:requirements :strips :typing :negative-preconditions :equality
                 :universal-preconditions :existential-preconditions
                 :disjunctive-preconditions)

  ; The same types as robot-actions.pddl, so that one object list grounded from
  ; a scene serves both domains. `item` is every physical body (the table is
  ; the item `table`), `movable` the items the robot may push or lift.
  (:types
    entity side - object
    hand item - entity
    movable - item)

  ; The four sides of an object, seen from the robot (docs: DESIGN.md section 2).
  (:constants front behind left right - side)

  (:predicates
    ; ?t lies on side ?s of ?o: t's footprint centre is in region(o, s)
    ; and t's footprint does not overlap o's.
    (on-side ?t - item ?o - item ?s - side)
    ; no other object's footprint intersects region(o, s).
    (free ?o - item ?s - side)
    ; ?c's footprint intersects region(o, s): ?c is one reason why
    ; (free ?o ?s) does not hold. (on-side ?c ?o ?s) implies it.
    (occupies ?c - item ?o - item ?s - side)
    ; ?obstacle is in the way of pushing ?pushed to side ?s of ?reference: learned, not
    ; seen. Refinement adds it when no candidate of that push-to-side was valid and most
    ; of those that hit another object hit ?obstacle (its blame counts); clear-path
    ; removes it.
    (obstructs ?obstacle - movable ?pushed - movable ?reference - item ?s - side))

  ; Push the target object ?tgt to the side ?s of object ?obj.
  ; ?tgt leaves whatever other side of ?obj it was on (the delete effects on
  ; the four constant sides; for ?s itself the add effect wins, as PDDL's
  ; delete-before-add semantics says). Whether the side ?tgt left becomes free
  ; is not known symbolically; the executive re-grounds after every action.
  (:action push-to-side
    :parameters (?tgt - movable ?obj - item ?s - side)
    :precondition (and (not (= ?tgt ?obj))
                       (free ?obj ?s)
                       (not (on-side ?tgt ?obj ?s))
                       (forall (?o - movable) (not (obstructs ?o ?tgt ?obj ?s))))
    :effect (and (not (on-side ?tgt ?obj front))
                 (not (on-side ?tgt ?obj behind))
                 (not (on-side ?tgt ?obj left))
                 (not (on-side ?tgt ?obj right))
                 (not (occupies ?tgt ?obj front))
                 (not (occupies ?tgt ?obj behind))
                 (not (occupies ?tgt ?obj left))
                 (not (occupies ?tgt ?obj right))
                 (not (free ?obj ?s))
                 (on-side ?tgt ?obj ?s)
                 (occupies ?tgt ?obj ?s)))

  ; Make the side ?s of object ?obj free by pushing the object ?clr that
  ; occupies it away. Listing 2 has two parameters (?obj ?s); the plan the
  ; thesis reports in section 5.2.4 names the object pushed away,
  ; (make-side-free ?sponge ?small-red-box ?right), and this three-argument
  ; form is used here so that the refinement knows which object to push.
  ; ?clr is the side's last occupant, so that (free ?obj ?s) follows.
  (:action make-side-free
    :parameters (?clr - movable ?obj - item ?s - side)
    :precondition (and (not (= ?clr ?obj))
                       (occupies ?clr ?obj ?s)
                       (not (free ?obj ?s))
                       (forall (?other - item) (or (= ?other ?clr)
                                                   (not (occupies ?other ?obj ?s)))))
    :effect (and (free ?obj ?s)
                 (not (occupies ?clr ?obj ?s))
                 (not (on-side ?clr ?obj ?s))))

  ; Push ?clr, one of several objects occupying side ?s of ?obj, out of that side
  ; (ours): the side stays occupied by the others, so it is not free yet; the
  ; last one leaves by make-side-free.
  (:action push-out-of-side
    :parameters (?clr - movable ?obj - item ?s - side)
    :precondition (and (not (= ?clr ?obj))
                       (occupies ?clr ?obj ?s)
                       (exists (?another - item) (and (not (= ?another ?clr))
                                                       (occupies ?another ?obj ?s))))
    :effect (and (not (occupies ?clr ?obj ?s))
                 (not (on-side ?clr ?obj ?s))))

  ; Push the object ?c that obstructs pushing ?tgt to side ?s of ?obj out of that push's
  ; path (the corridor ?tgt sweeps on its way to the region, and the hand behind it).
  ; Where ?c ends up relative to other objects is not known symbolically; the executive
  ; re-grounds after every action.
  (:action clear-path
    :parameters (?c - movable ?tgt - movable ?obj - item ?s - side)
    :precondition (and (not (= ?c ?tgt))
                       (not (= ?c ?obj))
                       (obstructs ?c ?tgt ?obj ?s))
    :effect (not (obstructs ?c ?tgt ?obj ?s))))
